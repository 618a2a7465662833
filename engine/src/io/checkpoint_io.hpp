// checkpoint_io.hpp — the /checkpoint group: everything needed to continue a
// world bit for bit (engine-internal; shared by records and checkpoint files).
#pragma once

#include <hdf5.h>

#include <cstdint>
#include <string>

#include "io/h5.hpp"
#include "rubble/world.hpp"

namespace rubble::io {

// Writes the world's complete state as group `name` under the file root:
// WorldDef attributes, n, step_count, time, counters, forces_valid, the
// particle arrays and the contact table with its history. frame_count is the
// number of record frames written when the checkpoint was taken (-1 for a
// standalone checkpoint file). Broadphase state is not stored: it is rebuilt.
void write_checkpoint_group(hid_t file, const std::string& name, const World& world,
                            std::int64_t frame_count, const h5::Where& w);

// Rebuilds a world from group `name`. threads > 0 overrides the stored
// thread count (results do not depend on it).
World read_checkpoint_group(hid_t file, const std::string& name, int threads, const h5::Where& w);

// The frame_count attribute of a checkpoint group.
std::int64_t checkpoint_frame_count(hid_t file, const std::string& name, const h5::Where& w);

}  // namespace rubble::io
