// record_check.cpp — the kill campaign's reader: opens a record (finished
// or .partial) the way `rubble analyze` and `render` do, reads every
// frame, loads the state of every restartable frame (rubble run --from) and
// the checkpoint.
//
// Exit status: 0 readable with a checkpoint, 3 readable without one (a run
// killed before its first checkpoint), 1 unreadable (message on stderr).
#include <cstdio>
#include <exception>

#include "rubble/record.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: record_check RECORD.h5[.partial]\n");
    return 2;
  }
  try {
    const rubble::RecordReader r(argv[1]);
    const auto steps = r.steps();
    for (int k = 0; k < r.frame_count(); ++k) {
      const rubble::RecordFrame f = r.frame(k);
      if (f.step != steps[static_cast<std::size_t>(k)] || (k > 0 && f.step <= steps[k - 1])) {
        std::fprintf(stderr, "%s: frame %d has step %lld out of order\n", argv[1], k,
                     static_cast<long long>(f.step));
        return 1;
      }
    }
    for (const int k : r.restart_frames()) {
      const rubble::World fw = r.load_frame_state(k, 1);
      if (fw.step_count() != steps[static_cast<std::size_t>(k)]) {
        std::fprintf(stderr, "%s: the state of frame %d is not at its step\n", argv[1], k);
        return 1;
      }
    }
    if (!r.has_checkpoint()) return 3;
    const rubble::World w = r.load_checkpoint(1);
    std::printf("%s: %d frames, checkpoint at step %lld\n", argv[1], r.frame_count(),
                static_cast<long long>(w.step_count()));
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
}
