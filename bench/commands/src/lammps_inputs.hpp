// lammps_inputs.hpp — LAMMPS inputs for the packing `rubble bench step` times
// (lammps_inputs.cpp; used by bench/lammps/compare).
#pragma once

#include <string>

#include "rubble/world.hpp"

namespace rubble::bench {

// Writes data.aggregate, in.contacts, in.gravity and gravity.table into dir
// (created if missing): the world's particles and velocities, material and
// step, each input running `warmup` untimed then `steps` timed steps (the
// gravity input a tenth of them). Throws rubble::Error naming the file when
// one already exists (nothing is written then) or cannot be written.
void write_lammps_inputs(const World& w, const std::string& dir, int warmup, int steps);

}  // namespace rubble::bench
