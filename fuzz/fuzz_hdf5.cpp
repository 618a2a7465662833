// fuzz_hdf5.cpp — libFuzzer target for the HDF5 loaders: RecordReader (meta,
// statics, frames, checkpoint, frame checkpoints) and load_checkpoint, on the
// input written to a temporary file.
//
// Contract under test (rubble/record.hpp): a damaged, truncated or foreign
// file throws rubble::Error naming the file; it never crashes, reads out of
// bounds or yields a world that indexes out of range. HDF5 itself is not
// instrumented: a crash inside libhdf5 shows up as a SEGV with an HDF5
// frame on top and is a finding against HDF5 1.10, not against rubble.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "rubble/error.hpp"
#include "rubble/record.hpp"
#include "rubble/world.hpp"

namespace {

std::string temp_path() {
  // One file per fuzzing process (libFuzzer -jobs/-workers run several).
  return "/tmp/rubble-fuzz-hdf5-" + std::to_string(::getpid()) + ".h5";
}

// Steps a loaded world a little: a checkpoint that loads must be runnable
// (contacts in range and sorted, finite state) or refused by step().
void exercise(rubble::World& w) {
  if (w.size() > 64) return;  // keep each execution fast
  try {
    w.set_threads(1);
    w.step(2);
  } catch (const rubble::Error&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = temp_path();
  if (std::FILE* f = std::fopen(path.c_str(), "wb")) {
    std::fwrite(data, 1, size, f);
    std::fclose(f);
  } else {
    return 0;
  }
  try {
    rubble::RecordReader r(path);
    (void)r.meta();
    (void)r.statics();
    (void)r.times();
    (void)r.steps();
    const int frames = r.frame_count();
    for (int k = 0; k < frames && k < 3; ++k) (void)r.frame(k);
    if (frames > 0) (void)r.frame(frames - 1);
    if (r.has_checkpoint()) {
      rubble::World w = r.load_checkpoint(1);
      exercise(w);
    }
    // Frame checkpoints (/checkpoints, rubble run --from).
    const std::vector<int> kept = r.restart_frames();
    for (std::size_t k = 0; k < kept.size() && k < 2; ++k) {
      rubble::World w = r.load_frame_state(kept[k], 1);
      exercise(w);
    }
  } catch (const rubble::Error&) {
  }
  try {
    rubble::World w = rubble::load_checkpoint(path, 1);
    exercise(w);
  } catch (const rubble::Error&) {
  }
  return 0;
}
