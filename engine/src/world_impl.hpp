// world_impl.hpp — the private state of rubble::World (engine-internal).
//
// Hot particle data live in structure-of-arrays vectors sized to the world's
// capacity at creation; nothing here grows inside step() unless the contact
// count exceeds its (generous) reservation.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include "broadphase.hpp"
#include "contact_kernel.hpp"
#include "contact_partition.hpp"
#include "rubble/gravity.hpp"
#include "rubble/world.hpp"

namespace rubble {

// std::allocator whose value-initialisation (vector::resize) leaves the
// elements uninitialised: the contact list is resized to its final length
// and then written, without first zeroing ~100 KB per step.
template <class T>
struct UninitAllocator : std::allocator<T> {
  template <class U>
  struct rebind {
    using other = UninitAllocator<U>;
  };
  UninitAllocator() = default;
  template <class U>
  UninitAllocator(const UninitAllocator<U>&) noexcept {}
  template <class U>
  void construct(U*) noexcept {}
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};
using ContactList = std::vector<Contact, UninitAllocator<Contact>>;

// Loops shorter than this run on one thread: a parallel region costs about
// a microsecond, the work of ~1000 particles or ~500 pairs.
inline constexpr std::size_t kMinParallelParticles = 2048;
inline constexpr std::size_t kMinParallelPairs = 2048;

// What one pass over the particles does (integrate.cpp).
enum class ParticlePass {
  kOpen,          // a step's first half: the half-kick with the last totals, the drift
  kForces,        // the force totals only (no time passes)
  kClose,         // the totals and the closing half-kick
  kCloseAndOpen,  // kClose, then the next step's kOpen in the same pass (inside step(n))
};

// What a drift leaves for the force evaluation that follows it: the packed
// bodies hold the drifted state, and `escaped` the particles that left the
// broadphase's near list (ascending ids). Without one (the evaluation of a
// state no drift produced) the bodies are packed and the broadphase is
// updated from scratch.
struct Drift {
  std::span<const std::int32_t> escaped;
};

// How a step's force stages share the threads: chosen from the definition
// once (choose_schedule, world_step.cpp), when it is created or changed.
enum class ForceSchedule : std::uint8_t {
  // Gravity, broadphase, contacts in order; a contact pass in chunks runs
  // in a team that goes on to the particle pass (one parallel region a
  // step instead of two).
  kInOrder,
  // Tree gravity on two threads: on refresh steps the broadphase and the
  // contacts (one chunk) run on the second thread while the first builds the
  // tree; other steps as kInOrder.
  kContactsBesideTree,
};

// One contact pass in progress (contact_stage.cpp): begin_contacts() sets it
// up, contact_chunk() runs chunk c on any thread, finish_contacts() merges
// the chunks' reports and throws the step errors.
struct ContactRun {
  int chunks = 0;                 // 0: no contacts in the step
  bool history_by_index = false;  // the pair list is the one the history was written for
  bool gathered = false;          // some totals are summed from the pair forces (chunks > 1)
  double dt_history = 0;          // time over which the springs advance
  std::span<const Broadphase::Pair> pairs;
  std::span<const Contact> prev;  // the last contacts, merge-joined for the history
  KernelOutput outs[ContactPartition::kMaxChunks];
  // The team also evaluates the step's gravity slice (prepared by
  // World::Impl::prepare_slice_in_team), after its contact chunks; the
  // first thread's seconds in it.
  bool gravity_slice = false;
  double gravity_s = 0;
};

ForceSchedule choose_schedule(const WorldDef& def);

// The particle arrays (ParticleArrays, rubble/world.hpp: x, y, vx, vy,
// angle, omega, radius, mass, inv_mass, inertia, inv_inertia, fx, fy,
// torque, gax, gay) are each (capacity), allocated at creation.
struct World::Impl : ParticleArrays {
  WorldDef def;
  int n = 0;  // particles in use
  std::int64_t step_count = 0;
  double time = 0;
  // fx, fy, torque are the forces of the current positions and velocities
  // (state, not a stage's note to another: false after creation, a change
  // of particles, velocities or definition, or a failed step; step() then
  // evaluates them before its first kick).
  bool forces_current = false;

  // Contacts touching after the last force evaluation, sorted by (i, j);
  // holds the history variables (delta_s, delta_r). prev_contacts holds the
  // last contacts while a new pair list's history is merge-joined from them
  // (the two swap only then; see begin_contacts).
  ContactList contacts;  // (n_contacts)
  ContactList prev_contacts;
  ContactPartition partition;      // the contact pass's chunks and per-pair arrays
  std::vector<KernelBody> bodies;  // (capacity) the contact pass's packed particles
  // Particles that escaped the broadphase's near list in the last drift, per
  // thread (threads x capacity), and all of them in ascending order.
  std::vector<std::vector<std::int32_t>> escaped_by_thread;
  std::vector<std::int32_t> escaped;

  Broadphase broadphase;
  ContactParams contact_params;                      // derived from material, rebuilt on change
  ContactPassFn contact_pass = nullptr;              // chosen once from the effects
  ForceSchedule schedule = ForceSchedule::kInOrder;  // chosen once from the definition
  GravityTree gravity_tree;
  // Sliced gravity (Effects::gravity_sliced): the positions the tree was
  // built from (capacity; state, in WorldState), whether they are of the
  // present particles, and whether the tree itself must be rebuilt from
  // them first (after a restore). gravity_phase: the slice this evaluation
  // runs, -1 for a full refresh.
  std::vector<double> tree_x, tree_y;
  bool tree_valid = false;
  bool tree_rebuild = false;
  int gravity_phase = -1;
  bool sliced_gravity() const {
    return def.effects.gravity_sliced && def.effects.gravity == GravityMode::kSelf &&
           def.effects.gravity_method == GravityMethod::kTree && def.effects.gravity_every > 1;
  }
  // This evaluation is a slice of the tree built earlier in its cycle (not
  // a build, nor a full refresh).
  bool slice_between_builds() const { return sliced_gravity() && gravity_phase > 0 && tree_valid; }

  Counters counters;
  StageTimes stage_times;

  // The stages of step() (world_step.cpp reads as their list).
  // The kick and drift opening a step (ParticlePass::kOpen).
  Drift open_step();
  void ensure_present_forces();  // the forces of the present state, if stale
  // The forces at the current positions and the particle pass that uses
  // them (kForces, kClose or kCloseAndOpen); the drift of kCloseAndOpen.
  std::optional<Drift> evaluate_forces(const std::optional<Drift>& drift, double dt_history,
                                       bool refresh_gravity, ParticlePass pass);
  void refresh_gravity(GravitySideWork side);
  // Sliced gravity between builds on a team of `team` threads: true (and
  // the slice prepared for run.gravity_slice) if this step's slice can run
  // in the contact pass's team; else refresh_gravity() runs it.
  bool prepare_slice_in_team(int team);
  GravityInput gravity_input() const;
  GravitySlice current_slice() const;  // the slice of gravity_phase > 0
  // The interleaved slots of one cycle (see current_slice()).
  int slice_slots() const { return 2 * def.effects.gravity_every - 1; }
  void evaluate_slice_in_team();  // every thread of the team
  void update_broadphase(const std::optional<Drift>& drift);
  // The contact stage in one chunk, on the calling thread (contact_stage.cpp).
  void contacts_in_one_chunk(double dt_history, bool bodies_packed);
  // The contact stage in chunks, in a team that goes on to the particle
  // pass (unless the contacts are about to be reported as an error).
  // Returns the seconds of the particle pass on the first thread.
  double contacts_then_particles(ContactRun& run, ParticlePass pass);
  void begin_contacts(ContactRun& run, double dt_history, bool bodies_packed, int max_chunks);
  void contact_chunk(ContactRun& run, int c);
  void finish_contacts(ContactRun& run);
  // The per-particle stages (integrate.cpp): a pass over all particles,
  // or over [b, e) on thread t of a team whose ranges ascend with t.
  // gather: sum the gathered particles' contact totals first.
  std::optional<Drift> particle_pass(ParticlePass pass);
  void particle_range(ParticlePass pass, std::size_t b, std::size_t e, int t, bool gather);
  Drift collect_escapes(int ranges);  // escaped_by_thread -> escaped, after a drift
  // The step errors (step_errors.cpp).
  [[noreturn]] void report_overlap(const OverlapReport& worst) const;
  void report_stiffness() const;  // throws if a contact breaks the omega dt bound
  // Threads for a loop over `items` (1 below the size where a parallel
  // region costs more than it saves; results never depend on it).
  int threads_for(std::size_t items, std::size_t min_items) const;
  void resize_thread_buffers();
};

}  // namespace rubble
