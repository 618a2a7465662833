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

// What one pass over the particles does (World::Impl::particle_pass).
enum class ParticlePass {
  kOpen,          // a step's first half: the half-kick with the last totals, the drift
  kForces,        // the force totals only (no time passes)
  kClose,         // the totals and the closing half-kick
  kCloseAndOpen,  // kClose, then the next step's kOpen in the same pass (inside step(n))
};

struct World::Impl {
  WorldDef def;
  int n = 0;  // particles in use
  std::int64_t step_count = 0;
  double time = 0;

  // Particle state, each (capacity).
  std::vector<double> x, y;      // position (m)
  std::vector<double> vx, vy;    // velocity (m/s)
  std::vector<double> angle;     // (rad)
  std::vector<double> omega;     // (rad/s)
  std::vector<double> radius;    // (m)
  std::vector<double> mass;      // (kg)
  std::vector<double> inv_mass;  // 1/m (1/kg)
  std::vector<double> inertia;   // J (kg m^2)
  std::vector<double> inv_inertia;
  std::vector<double> fx, fy;  // total force (N), last evaluation
  std::vector<double> torque;  // total torque (N m), last evaluation
  // Gravity accelerations of the last gravity evaluation (m/s^2), kept
  // between refreshes when gravity_every > 1 (part of the checkpoint).
  std::vector<double> gax, gay;

  // Contacts touching after the last force evaluation, sorted by (i, j);
  // holds the history variables (delta_s, delta_r). prev_contacts holds the
  // last contacts while a new pair list's history is merge-joined from them
  // (the two swap only then; see evaluate_contacts).
  ContactList contacts;  // (n_contacts)
  ContactList prev_contacts;
  // The contact pass sums each particle's contact forces into fx, fy, torque
  // itself, in chunks of whole particles: chunk c
  // takes the pairs whose i is in [split[c], split[c + 1]) (contiguous: pairs
  // are sorted by i). A particle with pairs in an earlier chunk (few: those
  // next to the split in space, ids being numbered in space) is `gathered`:
  // particle_pass() sums its pair forces from pair_forces, in the same
  // order. The split and the flags follow the pair list (split_version).
  static constexpr int kMaxChunks = 64;
  int split_chunks = 0;  // 0: no split computed
  std::uint64_t split_version = 0;
  std::int32_t split[kMaxChunks + 1] = {};
  std::vector<std::uint8_t> gathered;       // (capacity) 1: total from pair_forces
  std::vector<std::int32_t> gathered_ids;   // the gathered particles, ascending (may be none)
  std::vector<std::uint8_t> pair_gathered;  // (pairs) KernelOutput::pair_gathered
  // Force of each candidate pair of a gathered particle on its members.
  std::vector<PairForce> pair_forces;
  // The last contact pass left the totals of the gathered particles to
  // particle_pass() (false after a one-chunk pass: the flags may be stale).
  bool totals_gathered = false;
  // Spring history per candidate pair, written by the last contact pass
  // over the broadphase's pair list of version pair_hist_version.
  std::vector<PairHistory> pair_hist;
  std::uint64_t pair_hist_version = ~std::uint64_t{0};
  std::vector<KernelBody> bodies;
  bool bodies_current = false;
  // Particles that escaped the broadphase's near list in the last drift, per
  // thread (threads x capacity), and all of them in ascending order.
  std::vector<std::vector<std::int32_t>> escaped_by_thread;
  std::vector<std::int32_t> escaped;
  bool escapes_known = false;  // a drift found them since the last update

  Broadphase broadphase;
  ContactParams contact_params;          // derived from material, rebuilt on change
  ContactPassFn contact_pass = nullptr;  // chosen once from the effects
  GravityTree gravity_tree;

  Counters counters;
  StageTimes stage_times;
  bool forces_valid = false;  // forces of the current state computed

  // The stages of step(), in order (world.cpp).
  // A step is particle_pass(kOpen), then compute_forces(..., kClose), or
  // (within step(n)) compute_forces(..., kCloseAndOpen) for all but the
  // last; `pass` is kForces, kClose or kCloseAndOpen.
  void compute_forces(double dt_history, bool refresh_gravity, ParticlePass pass);
  void update_broadphase();
  // Over at most max_chunks chunks (in [1, kMaxChunks]), one per thread.
  // With `then`, the contact pass's team goes on to that particle pass
  // unless the contacts are about to be reported as an error; the result
  // says whether it ran (collect_escapes() is then the caller's).
  struct TeamPass {
    int ranges = 0;      // 0: the particle pass did not run
    double seconds = 0;  // its time on the first thread (StageTimes)
  };
  TeamPass evaluate_contacts(double dt_history, int max_chunks,
                             std::optional<ParticlePass> then = std::nullopt);
  // split, gathered, pair_gathered for this pair list (prev: the last contacts)
  void update_split(int chunks, std::span<const Contact> prev);
  void refresh_gravity(GravitySideWork side);
  // The per-particle stages (world.cpp), on every thread.
  void particle_pass(ParticlePass pass);
  // particle_pass() over the particles [b, e) on thread t (of a team whose
  // ranges ascend with t; collect_escapes() after the team).
  void particle_range(ParticlePass pass, std::size_t b, std::size_t e, int t);
  // The contact totals of the gathered particles in [b, e), from their
  // pair forces (after a multi-chunk contact pass).
  void sum_gathered_totals(std::size_t b, std::size_t e);
  void collect_escapes(int ranges);  // escaped_by_thread -> escaped, after a drift
  [[noreturn]] void report_overlap(const OverlapReport& worst) const;
  void report_stiffness() const;  // throws if a contact breaks the omega dt bound
  // Threads for a loop over `items` (1 below the size where a parallel
  // region costs more than it saves; results never depend on it).
  int threads_for(std::size_t items, std::size_t min_items) const;
  void resize_thread_buffers();
};

// Every per-particle array of the state, with its name and unit (the
// checkpoint's datasets, in file order): what a checkpoint stores and what
// renumbering the particles permutes (scenario/renumber.cpp).
struct StateArray {
  const char* name;
  const char* unit;
  std::vector<double> World::Impl::*member;
};
inline constexpr StateArray kStateArrays[] = {
    {"x", "m", &World::Impl::x},
    {"y", "m", &World::Impl::y},
    {"vx", "m/s", &World::Impl::vx},
    {"vy", "m/s", &World::Impl::vy},
    {"angle", "rad", &World::Impl::angle},
    {"omega", "rad/s", &World::Impl::omega},
    {"radius", "m", &World::Impl::radius},
    {"mass", "kg", &World::Impl::mass},
    {"inv_mass", "1/kg", &World::Impl::inv_mass},
    {"inertia", "kg m^2", &World::Impl::inertia},
    {"inv_inertia", "1/(kg m^2)", &World::Impl::inv_inertia},
    {"fx", "N", &World::Impl::fx},
    {"fy", "N", &World::Impl::fy},
    {"torque", "N m", &World::Impl::torque},
    {"gax", "m/s^2", &World::Impl::gax},
    {"gay", "m/s^2", &World::Impl::gay},
};

}  // namespace rubble
