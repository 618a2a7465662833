// rubble/aggregate.hpp — building aggregates: size distributions, formation
// by gravitational collapse (paper Sec. 3.1), surface boulders, and impacts.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "rubble/scenario.hpp"
#include "rubble/units.hpp"
#include "rubble/world.hpp"

namespace rubble {

// Deterministic uniform doubles in [0, 1) from a seed (splitmix64; the
// standard library's distributions are not portable across implementations).
class Random {
 public:
  explicit Random(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next_u64();
  double uniform() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }

 private:
  std::uint64_t state_;
};

// Diameters (m) drawn from the scenario's distribution, in a seeded random
// order: "bidisperse" gives count/2 of each of two diameters (equal numbers;
// more diameters are cycled), "powerlaw" samples P(>d) ~ d^-exponent on
// [d_min, d_max] by inverting the truncated CDF, `count` draws or, with
// total_mass > 0, draws until that total mass is reached.
std::vector<double> generate_diameters(const ParticleSpec& spec, const Material& material,
                                       std::uint64_t seed);

// Progress of a formation, reported every ~200 steps.
struct FormationStatus {
  std::string phase;            // "collapse (soft)", "relax", "boulders"
  std::int64_t step = 0;        // steps in this phase
  double time = 0;              // simulated time in this phase (s)
  double ke_ratio = 0;          // KE / |U_initial|
  std::int64_t stable_for = 0;  // steps the contact network has been unchanged
  int contacts = 0;
};

struct FormationReport {
  std::int64_t steps = 0;  // all phases
  double sim_time = 0;     // s
  double wall_seconds = 0;
  double initial_potential = 0;  // J
  double final_ke_ratio = 0;     // KE/|U0| regained in stable_steps from rest without drag
  // Every phase met the static criterion and the quenched packing stayed
  // below ke_threshold without drag (false: a time cap was hit; see log).
  bool reached_static = true;
  std::vector<std::string> log;  // one line per phase
};

// Forms an aggregate as the paper does: a nucleus at the origin and the
// other particles placed without overlap in an annulus collapse under
// self-gravity with viscous damping until static (KE < ke_threshold *
// |U_initial| and the contact network unchanged for stable_steps). The
// collapse may run at a softened modulus (soft_modulus_factor) and is then
// always relaxed at the true modulus with the true dt. Boulders, if any, are
// then released at rest at one aggregate diameter from the surface and
// settled the same way. The returned world is static and at rest (all
// velocities zero), with drag switched off and the scenario's effects
// otherwise, and its particles are numbered in space (spatial_order below).
World form_aggregate(const Scenario& scenario, int threads, FormationReport& report,
                     const std::function<void(const FormationStatus&)>& progress = {});

// Particle ids in spatial (Morton, Z-order) order of their centres: order[k]
// is the id that becomes k (ties keep id order). Neighbours then have nearby
// ids, which is what the parallel step's contiguous id ranges want: on two
// threads the contacts-only step of the 3000-particle aggregate is ~25%
// faster than with ids in random order. form_aggregate() numbers its result
// this way.
std::vector<std::int32_t> spatial_order(const StateView& state);

// A copy of `world` in which particle k is world's particle order[k]: every
// per-particle array (the last forces and the gravity cache too), the
// contacts with their spring history (members swapped where the order of a
// pair flips), the clock and the counters. The copy is the same physical
// state; its future steps sum forces in another order, so they match the
// original's to rounding, not bit for bit. Throws rubble::Error unless
// order is a permutation of 0..size()-1.
World renumber_particles(const World& world, std::span<const std::int32_t> order);

// Proposes dt = Hertz collision time of the lightest (smallest) pair at the
// given speed divided by steps_per_collision (the stiffest-lightest pair
// has the shortest collision time, t_c ~ r for equal spheres).
double propose_dt(const Material& material, double r_min, double speed, double steps_per_collision);

// The impact a scenario asks for, resolved on a concrete aggregate.
struct ImpactPlan {
  int target = -1;
  double direction[2] = {0, 0};  // unit vector
  double speed = 0;              // m/s
  double u_impact = 0;           // v0 units
  std::string description;       // one line for people
};

// Resolves target and direction (see scenarios/README.md "[impact]") on
// `world`, whose units (compute_units) give v0 for u_impact and the mean
// particle mass for mass_over_mean. Throws rubble::Error when no particle
// matches.
ImpactPlan plan_impact(const ImpactSpec& spec, const World& world, const Units& units);

// The unit vector along the local force chain through particle p: the most
// compressive principal direction of sum_c f_c (x) r_c over its contacts,
// oriented towards the aggregate's centre of mass. Zero if p has no contact.
void chain_direction(const World& world, int p, double out[2]);

// Contacts of particle p and the largest angle (rad) between consecutive
// directions from its centre to its contacts (2 pi with one contact, and
// with none). A gap below pi means the contacts leave no half-plane free:
// a kick in any direction has a compressive component at one of them.
struct ContactCage {
  int contacts = 0;
  double largest_gap = 0;
};
ContactCage contact_cage(const World& world, int p);

}  // namespace rubble
