// app.cpp — a client of the installed rubble package. It calls into every
// exported library (core, gravity, io, analysis, scenario) so that each one
// and each of their dependencies (Box2D, HDF5, OpenMP, toml++) must link.
#include <cstdio>
#include <string>
#include <vector>

#include "rubble/analysis.hpp"
#include "rubble/error.hpp"
#include "rubble/gravity.hpp"
#include "rubble/record.hpp"
#include "rubble/scenario.hpp"
#include "rubble/world.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: app CHECKPOINT.h5\n");
    return 2;
  }
  try {
    // core + gravity: two spheres falling together under self-gravity.
    rubble::WorldDef def = rubble::default_world_def();
    def.capacity = 2;
    def.dt = 1e-2;
    def.threads = 2;
    rubble::World world(def);
    world.add_particle({.x = -6, .radius = 5});
    world.add_particle({.x = 6, .radius = 5});
    world.step(100);
    if (!(world.state().vx[0] > 0)) throw rubble::Error("gravity did not attract");

    // io: checkpoint round trip (HDF5).
    rubble::save_checkpoint(world, argv[1], true);
    const rubble::World back = rubble::load_checkpoint(argv[1], 1);
    if (back.state_hash() != world.state_hash()) throw rubble::Error("checkpoint differs");

    // analysis: a quantile.
    std::vector<double> scratch;
    const std::vector<double> v{1, 2, 3};
    if (rubble::quantile(v, 0.5, scratch) != 2) throw rubble::Error("quantile");

    // scenario (toml++): a malformed file is reported, not printed.
    bool rejected = false;
    try {
      rubble::parse_scenario("[scenario\n", "bad.toml");
    } catch (const rubble::Error&) {
      rejected = true;
    }
    if (!rejected) throw rubble::Error("bad scenario accepted");

    std::printf("installed rubble works: state hash %016llx\n",
                static_cast<unsigned long long>(world.state_hash()));
    return 0;
  } catch (const rubble::Error& e) {
    std::fprintf(stderr, "app: %s\n", e.what());
    return 1;
  }
}
