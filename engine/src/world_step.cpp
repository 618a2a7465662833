// world_step.cpp — World::step: the fixed step as the list of its stages.
//
// step() is velocity Verlet (kick-drift-kick) for translation and rotation:
//   kick   v += dt/2 F/m,  omega += dt/2 T/J      (forces of the last evaluation)
//   drift  x += dt v,      angle += dt omega
//   gravity, broadphase, contacts                (forces at the new positions,
//                                                  dashpots with half-step velocities)
//   kick   v += dt/2 F/m,  omega += dt/2 T/J
//
// The stages and where they live:
//   open_step            the first kick and the drift         integrate.cpp
//   refresh_gravity      self-gravity (every gravity_every)   here, gravity/
//   update_broadphase    candidate pairs                      here, broadphase.cpp
//   contact stage        narrow phase, forces, history        contact_stage.cpp
//   particle pass        the totals, the closing kick (and    integrate.cpp
//                        within step(n) the next opening)
// Per-particle work runs in fused loops, pair work in one kernel pass; with
// several threads each is split into contiguous ranges. Every particle's
// forces are summed in one fixed order (its pairs in pair order), so results
// are bitwise identical for any thread count.
#include <algorithm>
#include <chrono>
#include <exception>

#include "world_impl.hpp"

namespace rubble {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace

ForceSchedule choose_schedule(const WorldDef& def) {
  // Only for two threads: with more, the contact stage would lose its other
  // chunks, which is unmeasured.
  const Effects& e = def.effects;
  return e.gravity == GravityMode::kSelf && e.gravity_method == GravityMethod::kTree &&
                 def.threads == 2
             ? ForceSchedule::kContactsBesideTree
             : ForceSchedule::kInOrder;
}

void World::step() {
  step(1);
}

void World::Impl::ensure_present_forces() {
  // Forces of the current state, needed for the first kick (after creation,
  // particle changes or a velocity impulse). Springs do not advance: no time
  // has passed. Gravity is refreshed whole (its cache may be stale). A
  // failure leaves forces_current false (it is set only at the end).
  if (forces_current) return;
  gravity_phase = -1;
  evaluate_forces(std::nullopt, 0.0, true, ParticlePass::kForces);
}

void World::warm_up() {
  Impl& w = *impl_;
  // Exactly the evaluation step() opens with: step() then skips it.
  w.ensure_present_forces();
  // The OpenMP team of def.threads (its first region allocates it).
  int started = 0;
#pragma omp parallel num_threads(w.def.threads) if (w.def.threads > 1) reduction(+ : started)
  started += 1;
  (void)started;
}

void World::step(int count) {
  if (count <= 0) return;
  Impl& w = *impl_;
  w.ensure_present_forces();
  const bool sliced = w.sliced_gravity();
  std::optional<Drift> drift = w.open_step();
  try {
    for (int k = 0; k < count; ++k) {
      // Forces at the new positions, closed by the second half-kick; within
      // the count, the pass that closes a step also opens the next one (its
      // half-kick and drift), which no caller observes in between.
      // Sliced: every step evaluates its slice (phase), phase 0 builds the
      // tree; else one step in gravity_every refreshes all of it.
      const auto phase = static_cast<int>((w.step_count + 1) % w.def.effects.gravity_every);
      const bool refresh = sliced || phase == 0;
      w.gravity_phase = sliced ? phase : -1;
      const ParticlePass close = k + 1 < count ? ParticlePass::kCloseAndOpen : ParticlePass::kClose;
      drift = w.evaluate_forces(drift, w.def.dt, refresh, close);
      ++w.step_count;
      w.time += w.def.dt;
      ++w.counters.steps;
    }
  } catch (...) {
    // A failed evaluation (dt too large) leaves the totals partial: the
    // state is the failing step's drift, and its forces are evaluated again
    // before any further kick.
    w.forces_current = false;
    throw;
  }
}

Drift World::Impl::open_step() {
  const auto t = Clock::now();
  const std::optional<Drift> drift = particle_pass(ParticlePass::kOpen);
  stage_times.integrate += seconds_since(t);
  return *drift;
}

namespace {

// The broadphase and contact stages as side work of a tree-gravity refresh
// (ForceSchedule::kContactsBesideTree): errors are kept and rethrown after
// the refresh.
struct SideContacts {
  World::Impl* world;
  const std::optional<Drift>* drift;
  double dt_history;
  double broadphase_s = 0, contacts_s = 0;
  std::exception_ptr error;
};

void run_side_contacts(void* context) {
  auto& stage = *static_cast<SideContacts*>(context);
  try {
    auto t = Clock::now();
    stage.world->update_broadphase(*stage.drift);
    stage.broadphase_s = seconds_since(t);
    t = Clock::now();
    stage.world->contacts_in_one_chunk(stage.dt_history, stage.drift->has_value());
    stage.contacts_s = seconds_since(t);
  } catch (...) {
    stage.error = std::current_exception();
  }
}

}  // namespace

std::optional<Drift> World::Impl::evaluate_forces(const std::optional<Drift>& drift,
                                                  double dt_history, bool refresh,
                                                  ParticlePass pass) {
  // Only a tree build leaves the second thread free for the contacts.
  const bool builds = !sliced_gravity() || gravity_phase <= 0;
  if (refresh && builds && schedule == ForceSchedule::kContactsBesideTree) {
    // Sorting and building the tree run on one thread; the contact stage
    // (one chunk: the same bits as any other split) runs on the second one
    // meanwhile. Its own time counts as broadphase and contacts, the rest
    // of the combined stage as gravity.
    SideContacts side{.world = this, .drift = &drift, .dt_history = dt_history, .error = {}};
    const auto t = Clock::now();
    refresh_gravity({&run_side_contacts, &side});
    const double both = seconds_since(t);
    if (side.error) std::rethrow_exception(side.error);
    stage_times.broadphase += side.broadphase_s;
    stage_times.contacts += side.contacts_s;
    stage_times.gravity += std::max(0.0, both - side.broadphase_s - side.contacts_s);
  } else {
    // Gravity before the contact pass (it does not depend on the contacts):
    // then a failing contact stage leaves the same refreshed gravity as the
    // side path, and the contact pass's team can go on to the particle pass
    // (a two-thread contacts-only step ~4% faster, measured).
    auto t = Clock::now();
    update_broadphase(drift);
    stage_times.broadphase += seconds_since(t);
    t = Clock::now();
    ContactRun run;
    begin_contacts(run, dt_history, drift.has_value(), ContactPartition::kMaxChunks);
    const double begin_s = seconds_since(t);
    // Between two builds, a sliced step's gravity runs in the contact
    // pass's team: one parallel region (and barrier) less per step. Neither
    // the broadphase nor begin_contacts() throws, so gravity after them
    // leaves the same state as gravity first.
    t = Clock::now();
    run.gravity_slice = refresh && run.chunks > 1 && prepare_slice_in_team(run.chunks);
    if (refresh && !run.gravity_slice) refresh_gravity({});
    stage_times.gravity += seconds_since(t);
    stage_times.contacts += begin_s;
    t = Clock::now();
    if (run.chunks > 1) {
      // The particle pass (and the gravity slice) ran in the contact pass's
      // team; their times (on the first thread) count as integration and
      // gravity.
      const double particles_s = contacts_then_particles(run, pass);
      if (run.gravity_slice) gravity_tree.finish_slice();
      stage_times.contacts += std::max(0.0, seconds_since(t) - particles_s - run.gravity_s);
      stage_times.integrate += particles_s;
      stage_times.gravity += run.gravity_s;
      forces_current = true;
      return pass == ParticlePass::kCloseAndOpen ? std::optional<Drift>(Drift{escaped})
                                                 : std::nullopt;
    }
    if (run.chunks == 1) {
      contact_chunk(run, 0);
      finish_contacts(run);
    }
    stage_times.contacts += seconds_since(t);
  }
  const auto t = Clock::now();
  std::optional<Drift> next = particle_pass(pass);
  stage_times.integrate += seconds_since(t);
  forces_current = true;
  return next;
}

void World::Impl::update_broadphase(const std::optional<Drift>& drift) {
  if (broadphase.margin() <= 0 && n > 0) {
    // Default margin: a tenth of the smallest radius.
    broadphase.set_margin(0.1 * *std::min_element(radius.begin(), radius.begin() + n));
  }
  const int moved =
      drift ? broadphase.update_escaped(x.data(), y.data(), radius.data(), n, drift->escaped)
            : broadphase.update(x.data(), y.data(), radius.data(), n);
  counters.proxy_moves += moved;
}

GravityInput World::Impl::gravity_input() const {
  const auto sz = static_cast<std::size_t>(n);
  return GravityInput{std::span<const double>(x.data(), sz), std::span<const double>(y.data(), sz),
                      std::span<const double>(mass.data(), sz),
                      std::span<const double>(radius.data(), sz), def.gravitational_constant};
}

GravitySlice World::Impl::current_slice() const {
  // Slots of a cycle: 2k - 1 interleaved ones; the build step (phase 0)
  // evaluates one, every other step two, so that sorting and building the
  // tree (~1/9 of a full evaluation at N = 3000, measured with `rubble
  // bench step --ab-sliced`) roughly fills the build step's missing slot.
  return {.begin = 2 * gravity_phase - 1,
          .end = 2 * gravity_phase + 1,
          .count = slice_slots(),
          .build = false};
}

bool World::Impl::prepare_slice_in_team(int team) {
  // A restored world rebuilds its tree first: refresh_gravity() does that.
  if (!slice_between_builds() || tree_rebuild || team < 2) return false;
  const auto sz = static_cast<std::size_t>(n);
  gravity_tree.prepare_slice(gravity_input(), def.effects.tree_theta,
                             std::span<double>(gax.data(), sz), std::span<double>(gay.data(), sz),
                             def.threads, current_slice());
  return true;
}

void World::Impl::evaluate_slice_in_team() {
  const auto sz = static_cast<std::size_t>(n);
  gravity_tree.evaluate_slice_in_team(gravity_input(), std::span<double>(gax.data(), sz),
                                      std::span<double>(gay.data(), sz), current_slice());
}

void World::Impl::refresh_gravity(GravitySideWork side) {
  const Effects& e = def.effects;
  if (e.gravity != GravityMode::kSelf) return;
  const auto sz = static_cast<std::size_t>(n);
  const GravityInput in = gravity_input();
  const std::span<double> ax(gax.data(), sz), ay(gay.data(), sz);
  if (e.gravity_method == GravityMethod::kDirect) {
    gravity_direct(in, ax, ay, def.threads);
  } else if (!sliced_gravity()) {
    gravity_tree.accelerations(in, e.tree_theta, ax, ay, def.threads, side);
  } else {
    if (slice_between_builds()) {
      if (tree_rebuild) {
        // Restored between two builds: the tree of the stored positions.
        const GravityInput built{std::span<const double>(tree_x.data(), sz),
                                 std::span<const double>(tree_y.data(), sz), in.mass, in.radius,
                                 in.gravitational_constant};
        gravity_tree.build(built, e.tree_theta);
        tree_rebuild = false;
      }
      gravity_tree.accelerations(in, e.tree_theta, ax, ay, def.threads, side, current_slice());
      return;  // a slice: the cycle's refresh was counted at its build
    }
    // A build: slice 0 of a cycle, or all slices (gravity_phase -1, or no
    // tree yet).
    const bool all = gravity_phase < 0 || !tree_valid;
    std::copy(x.begin(), x.begin() + n, tree_x.begin());
    std::copy(y.begin(), y.begin() + n, tree_y.begin());
    tree_valid = true;
    tree_rebuild = false;
    gravity_tree.accelerations(
        in, e.tree_theta, ax, ay, def.threads, side,
        {.begin = 0, .end = 1, .count = all ? 1 : slice_slots(), .build = true});
  }
  ++counters.gravity_evaluations;
}

}  // namespace rubble
