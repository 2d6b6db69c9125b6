// Conversions shared by the game, problem and co-evolution bindings.
#pragma once
#include "coevo/gne/quadratic_game.hpp"
#include "coevo/gne/result.hpp"
#include "coevo/gne/sets.hpp"
#include "common.hpp"

namespace coevo::python {

/// A number (scalar q I), a 1-D array (diagonal) or an n x n array (dense), or a coevo.gne.Weight.
gne::Weight to_weight(const py::handle& obj, const std::string& name, Index n);
/// A coevo.gne set object; None gives the orthant of dimension p.
gne::Set to_set(const py::handle& obj, const std::string& name, Index p);
/// What a GNE solver's per-iteration callback receives.
py::dict iteration_dict(const gne::IterationInfo& it);

}  // namespace coevo::python
