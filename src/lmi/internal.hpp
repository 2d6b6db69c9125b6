// Internal helpers of src/lmi shared by model.cpp and compile.cpp (not installed).
#pragma once
#include "coevo/lmi/model.hpp"

namespace coevo::lmi::detail {

inline bool is_negative(Sense s) { return s == Sense::NegativeSemidefinite || s == Sense::NegativeDefinite; }
inline bool is_strict(Sense s) { return s == Sense::NegativeDefinite || s == Sense::PositiveDefinite; }

/// Local-tagged indices (id + 1) << 40 | k  ->  global scalar indices.
LinearForm resolve(const LinearForm& f, const std::vector<Index>& offsets);

}  // namespace coevo::lmi::detail
