// rubble/world.hpp — the step library: a fixed-capacity world of spheres in a
// plane, advanced by a deterministic fixed-step integrator.
//
//   rubble::WorldDef def = rubble::default_world_def();
//   def.capacity = 1000;
//   def.dt = 4e-3;
//   rubble::World world(def);
//   world.add_particle({.x = 0, .y = 0, .radius = 5});
//   world.step(100);
//
// Nothing here includes Box2D, HDF5 or GL headers.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "rubble/contact.hpp"
#include "rubble/material.hpp"

namespace rubble {

inline constexpr double kGravitationalConstant = 6.674e-11;  // G (m^3 kg^-1 s^-2)

enum class GravityMode : std::uint8_t {
  none,     // no gravity at all: the gravity stage is not in the step
  self,     // 3D Newtonian attraction between every pair of spheres
  uniform,  // a constant acceleration (Effects::uniform_gravity)
};

enum class GravityMethod : std::uint8_t {
  direct,  // exact O(N^2) pairwise summation
  tree,    // Barnes-Hut quadtree, monopole + quadrupole, opening angle theta
};

// The physical effects assembled into the step. Each one costs nothing when
// off: the world picks a kernel specialised for exactly this set once, at
// creation, so no disabled effect is branched on per contact or particle.
struct Effects {
  bool contacts = true;        // Hertz normal force (+ the terms below)
  bool friction = true;        // Mindlin-Deresiewicz tangential force
  bool rolling = true;         // spring-dashpot rolling resistance
  bool track_failures = true;  // record sliding / rolling failure events
  GravityMode gravity = GravityMode::self;
  GravityMethod gravity_method = GravityMethod::tree;
  double tree_theta = 0.5;                 // Barnes-Hut opening angle (-)
  int gravity_every = 1;                   // refresh gravity every k steps (k >= 1)
  double uniform_gravity[2] = {0.0, 0.0};  // m/s^2, with GravityMode::uniform
  double viscous_damping = 0.0;            // c in F = -c m v (1/s), formation only
};

// Plain definition of a world; fill it from default_world_def().
struct WorldDef {
  int capacity = 0;     // maximum number of particles, fixed for the world's life
  double dt = 0.0;      // time step (s), > 0
  Material material{};  // one material for all particles
  Effects effects{};
  int threads = 1;  // worker threads (results are identical for any count)
  double gravitational_constant = kGravitationalConstant;
  // Broadphase margin (m) by which AABBs are fattened; <= 0 picks
  // 0.1 * the smallest radius when the first step runs.
  double broadphase_margin = 0.0;
};

WorldDef default_world_def();

// One particle to add; velocities in m/s and rad/s.
struct ParticleDef {
  double x = 0, y = 0;    // position (m)
  double radius = 0;      // (m), > 0
  double vx = 0, vy = 0;  // velocity (m/s)
  double angle = 0;       // (rad)
  double omega = 0;       // angular velocity about the plane normal (rad/s)
};

// Read-only view of the particle state (structure of arrays, each of
// length size()). Valid until the next add_particle() or load.
struct StateView {
  std::span<const double> x, y;     // position (m)
  std::span<const double> vx, vy;   // velocity (m/s)
  std::span<const double> angle;    // (rad)
  std::span<const double> omega;    // (rad/s)
  std::span<const double> radius;   // (m)
  std::span<const double> mass;     // (kg)
  std::span<const double> inertia;  // J (kg m^2)
  std::span<const double> fx, fy;   // total force of the last evaluation (N)
  std::span<const double> torque;   // total torque of the last evaluation (N m)
  std::size_t size() const { return x.size(); }
};

struct Energies {
  double kinetic_translational = 0;  // J
  double kinetic_rotational = 0;     // J
  double gravitational = 0;          // J, 0 without self gravity
  double elastic = 0;                // J, stored in Hertz normal springs
  double total() const {
    return kinetic_translational + kinetic_rotational + gravitational + elastic;
  }
};

// Work counters: what the step actually did (used to prove that disabled
// effects cost nothing).
struct Counters {
  std::int64_t steps = 0;
  std::int64_t gravity_evaluations = 0;
  std::int64_t contact_evaluations = 0;  // narrow-phase pair tests
  std::int64_t proxy_moves = 0;          // broadphase re-insertions
  std::int64_t sliding_events = 0;       // contact-steps at the Coulomb cap
  std::int64_t rolling_events = 0;       // contact-steps at the rolling cap
};

// Stage timing of the last step() calls, accumulated (seconds).
struct StageTimes {
  double broadphase = 0, contacts = 0, gravity = 0, integrate = 0;
};

class World {
 public:
  // Throws rubble::Error if the definition is invalid (capacity <= 0,
  // dt <= 0, threads < 1, material out of range, gravity_every < 1, ...).
  explicit World(const WorldDef& def);
  ~World();
  World(World&&) noexcept;
  World& operator=(World&&) noexcept;
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // Adds a particle between steps and returns its id (ids are 0, 1, 2, ...
  // in order of addition). Throws rubble::Error when full, when the radius
  // is not positive or a value is not finite.
  int add_particle(const ParticleDef& p);

  // Changes a particle's velocity (an impact: a velocity impulse). Throws
  // rubble::Error for a bad id.
  void set_velocity(int id, double vx, double vy);
  void set_angular_velocity(int id, double omega);

  // Advance by one fixed step / n fixed steps. No heap allocation, I/O or
  // locking once warmed up. Throws rubble::Error (with the step, the pair
  // and a safe dt) if a contact overlaps by more than the radius of the
  // smaller sphere, which only happens when dt is far too large.
  void step();
  void step(int n);

  const WorldDef& def() const;
  double dt() const;
  double time() const;              // simulated time (s)
  std::int64_t step_count() const;  // steps taken
  int size() const;                 // particles
  StateView state() const;
  // Contacts touching after the last step, sorted by (i, j), i < j.
  std::span<const Contact> contacts() const;
  // All energies; the gravitational part is an O(N^2) sum (diagnostics).
  Energies energies() const;
  // Translational + rotational kinetic energy (J), O(N).
  double kinetic_energy() const;
  const Counters& counters() const;
  const StageTimes& stage_times() const;
  void reset_counters();

  // Changes effects between steps (e.g. formation -> impact). Throws
  // rubble::Error for invalid values.
  void set_effects(const Effects& effects);
  void set_material(const Material& material);
  void set_dt(double dt);
  void set_threads(int threads);
  // Restarts the clock: time() = 0 and step_count() = 0 (e.g. at an impact,
  // so that frames count from it). The state is unchanged.
  void reset_clock();

  // 64-bit FNV-1a hash over the bits of the complete dynamic state
  // (positions, velocities, angles, angular velocities, forces, contact
  // history, step count). Equal hashes = bitwise-equal states.
  std::uint64_t state_hash() const;

  // Internal access for the library's own modules (checkpoint I/O, tests).
  struct Impl;
  Impl& impl() { return *impl_; }
  const Impl& impl() const { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace rubble
