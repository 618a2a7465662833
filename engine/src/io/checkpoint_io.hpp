// checkpoint_io.hpp — the /checkpoint group: everything needed to continue a
// world bit for bit (engine-internal; shared by records and checkpoint files).
#pragma once

#include <hdf5.h>

#include <cstdint>
#include <string>
#include <vector>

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

// The checkpoint of a running record lives in its own file beside it
// ("DIR/record.h5" -> "DIR/record.checkpoint.h5"), replaced whole by a
// rename: the record itself only ever grows (SWMR), and close() copies the
// last checkpoint into the finished record.
std::string checkpoint_sidecar(const std::string& record_path);

// Frame checkpoints ([output] checkpoint_frames): the full state at frame K
// of a running record in its own file ("DIR/record.h5" ->
// "DIR/record.frame-K.checkpoint.h5", frame_count K + 1); close() copies
// them into the finished record as /checkpoints/frame_K, listed in the
// dataset /checkpoints/frames.
std::string frame_checkpoint_sidecar(const std::string& record_path, std::int64_t frame);
// The frames of the frame checkpoint files beside a record, ascending.
std::vector<std::int64_t> frame_checkpoint_sidecars(const std::string& record_path);
inline constexpr const char* kFrameCheckpoints = "/checkpoints";
std::string frame_checkpoint_group(std::int64_t frame);  // "/checkpoints/frame_K"

// The step_count attribute of a checkpoint group.
std::int64_t checkpoint_step(hid_t file, const std::string& name, const h5::Where& w);

// Writes a checkpoint file (format "rubble-checkpoint", group /checkpoint
// with frame_count) under "<path>.partial" and renames it over path, so a
// kill leaves the old file or the new one, never half of one.
void write_checkpoint_file(const std::string& path, const World& world, std::int64_t frame_count);

}  // namespace rubble::io
