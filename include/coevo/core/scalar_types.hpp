// The Eigen typedefs of core/types.hpp in any scalar S: the GNE solvers and the co-evolution loop
// run in the game's scalar (gne::scalar_t: double or long double). VecX<double> is Vec, etc.
#pragma once
#include "coevo/core/types.hpp"

namespace coevo {

template <typename S>
using VecX = Eigen::Matrix<S, Eigen::Dynamic, 1>;
template <typename S>
using MatX = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
template <typename S>
using SpMatX = Eigen::SparseMatrix<S, Eigen::ColMajor, int>;
template <typename S>
using TripletX = Eigen::Triplet<S, int>;

}  // namespace coevo
