// fuzz_make_seeds.cpp — writes small valid seed files for fuzz_hdf5 into the
// folder given as the first argument: a standalone checkpoint and a record
// with contacts, stress and coordination fields, each of a few particles.
// Small seeds keep mutations meaningful and executions fast.
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "rubble/error.hpp"
#include "rubble/record.hpp"
#include "rubble/world.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_make_seeds DIR\n");
    return 2;
  }
  const std::string dir = argv[1];
  std::filesystem::create_directories(dir);
  try {
    rubble::WorldDef def = rubble::default_world_def();
    def.capacity = 4;
    def.dt = 1e-3;
    def.effects.gravity_method = rubble::GravityMethod::kDirect;
    rubble::World w(def);
    // Three touching spheres and a free one: contacts with spring history.
    w.add_particle({.x = 0, .y = 0, .radius = 2.5, .vx = 0.01});
    w.add_particle({.x = 4.99, .y = 0, .radius = 2.5});
    w.add_particle({.x = 2.5, .y = 4.3, .radius = 2.5, .omega = 0.001});
    w.add_particle({.x = 30, .y = 0, .radius = 5});
    w.step(3);
    rubble::save_checkpoint(w, dir + "/checkpoint.h5", true);

    rubble::RecordMeta meta;
    meta.scenario_name = "seed";
    meta.scenario_text = "[particles]\n";
    meta.extra["total_steps"] = "2";
    const rubble::FrameFields fields{true, true, true};
    const std::string rec = dir + "/record.h5";
    std::filesystem::remove(rec);
    rubble::RecordWriter writer(rec, meta, w, fields, true);
    const std::vector<double> stress(4 * 4, 1.0);
    const std::vector<std::int32_t> coordination{2, 2, 2, 0};
    for (int k = 0; k < 2; ++k) {
      writer.append_frame(w, &stress, &coordination);
      if (k == 0) writer.write_frame_checkpoint(w);  // /checkpoints/frame_0
      w.step();
    }
    writer.write_checkpoint(w);
    writer.close();
  } catch (const rubble::Error& e) {
    std::fprintf(stderr, "fuzz_make_seeds: %s\n", e.what());
    return 1;
  }
  return 0;
}
