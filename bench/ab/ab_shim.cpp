// ab_shim.cpp — a C interface to one build of the engine, for bench/ab:
// two builds of it (two revisions) are loaded side by side into one process
// and timed alternately. Only the public API is used, so any revision with
// the same API builds it.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "rubble/gravity.hpp"
#include "rubble/record.hpp"
#include "rubble/world.hpp"

namespace {

using namespace rubble;

// `copies` copies of `src` on a square grid one diameter (+ 2 m) apart, as
// bench_step tiles its larger aggregates (a copy of its own: the shim must
// build against older revisions too, with only their public API).
World tile(const World& src, int copies, int threads) {
  const StateView s = src.state();
  double lo_x = INFINITY, hi_x = -INFINITY, lo_y = INFINITY, hi_y = -INFINITY;
  for (std::size_t k = 0; k < s.size(); ++k) {
    lo_x = std::min(lo_x, s.x[k] - s.radius[k]);
    hi_x = std::max(hi_x, s.x[k] + s.radius[k]);
    lo_y = std::min(lo_y, s.y[k] - s.radius[k]);
    hi_y = std::max(hi_y, s.y[k] + s.radius[k]);
  }
  const double pitch = std::max(hi_x - lo_x, hi_y - lo_y) + 2.0;
  const int side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(copies))));
  WorldDef def = src.def();
  def.capacity = copies * src.size();
  def.threads = threads;
  World w(def);
  for (int c = 0; c < copies; ++c) {
    const double ox = pitch * (c % side - 0.5 * (side - 1));
    const double oy = pitch * (c / side - 0.5 * (side - 1));
    for (std::size_t k = 0; k < s.size(); ++k) w.add_particle(particle_def(s, k, ox, oy));
  }
  return w;
}

std::uint64_t fnv(std::uint64_t h, double v) {
  std::uint64_t u;
  std::memcpy(&u, &v, sizeof u);
  return (h ^ u) * 1099511628211ull;
}

struct TreeCase {
  World world;
  GravityTree tree;
  std::vector<double> ax, ay;
  int threads;
};

}  // namespace

extern "C" {

// The aggregate (times `tiles`), its effects as rubble bench step sets them
// (tree gravity at theta = 0.5 every step, sliced over 5, or none; no drag) and its
// farthest particle struck towards the centre of mass at 0.05 m/s.
void* ab_world_make(const char* path, int threads, int gravity, int tiles) {
  World base = load_checkpoint(path, threads);
  auto* w = new World(tiles > 1 ? tile(base, tiles, threads) : std::move(base));
  Effects e = w->def().effects;
  // By value (none = 0, self = 1; tree = 1): the shim builds against every
  // revision, before and after the enumerators became kNone, kSelf, kTree.
  e.gravity = static_cast<GravityMode>(gravity ? 1 : 0);
  e.gravity_method = static_cast<GravityMethod>(1);
  e.tree_theta = 0.5;
  e.gravity_every = 1;
  // 2: the scenario default's tree every 5 steps, sliced (revisions with
  // Effects::gravity_sliced only).
  if (gravity == 2) {
    e.gravity_every = 5;
    e.gravity_sliced = true;
  }
  e.viscous_damping = 0;
  w->set_effects(e);
  const StateView s = w->state();
  double cx = 0, cy = 0, m = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    cx += s.mass[i] * s.x[i];
    cy += s.mass[i] * s.y[i];
    m += s.mass[i];
  }
  cx /= m;
  cy /= m;
  std::size_t far = 0;
  double best = -1;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double d = std::hypot(s.x[i] - cx, s.y[i] - cy);
    if (d > best) {
      best = d;
      far = i;
    }
  }
  w->set_velocity(static_cast<int>(far), s.vx[far] + 0.05 * (cx - s.x[far]) / best,
                  s.vy[far] + 0.05 * (cy - s.y[far]) / best);
  return w;
}

void ab_world_step(void* w, int steps) {
  static_cast<World*>(w)->step(steps);
}

std::uint64_t ab_world_hash(void* w) {
  return static_cast<World*>(w)->state_hash();
}

// One tree-gravity call on the aggregate's particles at theta = 0.5.
void* ab_tree_make(const char* path, int threads) {
  auto* t = new TreeCase{load_checkpoint(path, threads), {}, {}, {}, threads};
  t->ax.resize(static_cast<std::size_t>(t->world.size()));
  t->ay.resize(t->ax.size());
  return t;
}

void ab_tree_run(void* p, int calls) {
  auto* t = static_cast<TreeCase*>(p);
  const StateView s = t->world.state();
  const GravityInput in{s.x, s.y, s.mass, s.radius, t->world.def().gravitational_constant};
  for (int k = 0; k < calls; ++k) t->tree.accelerations(in, 0.5, t->ax, t->ay, t->threads);
}

std::uint64_t ab_tree_hash(void* p) {
  const auto* t = static_cast<TreeCase*>(p);
  std::uint64_t h = 1469598103934665603ull;
  for (std::size_t i = 0; i < t->ax.size(); ++i) h = fnv(fnv(h, t->ax[i]), t->ay[i]);
  return h;
}

}  // extern "C"
