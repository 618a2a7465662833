// rubble/world_analysis.hpp — the analysis of rubble/analysis.hpp applied to
// a World's current state (analysis.hpp itself works on plain arrays).
#pragma once

#include <cstdint>
#include <vector>

#include "rubble/analysis.hpp"
#include "rubble/units.hpp"
#include "rubble/world.hpp"

namespace rubble {

// The structure input of the world's state (spans into the world: valid
// until it steps or changes).
StructureInput structure_input(const World& world, const Units& units);

// Per-particle stress tensors (N x 4, SI) and coordination numbers of the
// world's current state (quadron areas + paper eq. 3).
void frame_stress(const World& world, std::vector<double>& stress,
                  std::vector<std::int32_t>& coordination);

}  // namespace rubble
