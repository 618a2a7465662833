// test_impact_util.hpp — the hand-built packings and helpers of the impact
// tests (test_impact.cpp: targets; test_impact_chain.cpp: caged interior
// targets, the local chain, directions and magnitude).
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "rubble/aggregate.hpp"
#include "rubble/error.hpp"
#include "rubble/units.hpp"
#include "rubble/world.hpp"

namespace rubble::impact_test {

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kR = 5.0;  // radius of the 10 m particles (m)

inline double deg(double a) {
  return a * kPi / 180;
}

// A world of the given particles, no gravity (the rules are geometric or
// read the contact forces; no physics needed beyond one contact pass).
inline World make_world(const std::vector<ParticleDef>& particles) {
  WorldDef def = default_world_def();
  def.capacity = std::max(1, static_cast<int>(particles.size()));
  def.dt = 1e-5;
  def.effects.gravity = GravityMode::kNone;
  World w(def);
  for (const ParticleDef& p : particles) w.add_particle(p);
  return w;
}

// One step computes the contacts and their forces. With dt = 1e-5 s the
// particles move by ~a dt^2 ~ 1e-11 m, far below the overlaps (>= 1e-5 m),
// and the dashpot term gamma_n u_n is ~1e-4 of the Hertz force.
inline World loaded_world(const std::vector<ParticleDef>& particles) {
  World w = make_world(particles);
  w.step();
  return w;
}

inline void centre_of_mass(const World& w, double& cx, double& cy) {
  const Point2 c = rubble::centre_of_mass(w.state());
  cx = c.x;
  cy = c.y;
}

// A hexagonal patch of 10 m disks, all lattice sites within hex distance
// `rings` of the centre, offset by (ox, oy). Neighbours overlap by 1e-3 of
// the spacing, so that a ray through the point where two outer disks touch
// still crosses both. ring[k] is particle k's hex distance from the centre
// (0: the central particle, `rings`: the outer boundary).
struct HexPatch {
  std::vector<ParticleDef> particles;
  std::vector<int> ring;
  std::vector<int> i, j;  // lattice coordinates: x = (2i + j) a, y = sqrt(3) j a
  double spacing = 0;
  int index(int ii, int jj) const {
    for (std::size_t k = 0; k < i.size(); ++k) {
      if (i[k] == ii && j[k] == jj) return static_cast<int>(k);
    }
    return -1;
  }
};

inline HexPatch hex_patch(int rings, double ox, double oy) {
  HexPatch h;
  h.spacing = 2 * kR * (1 - 1e-3);
  const double a = 0.5 * h.spacing;
  for (int jj = -rings; jj <= rings; ++jj) {
    for (int ii = -rings; ii <= rings; ++ii) {
      const int dist = std::max({std::abs(ii), std::abs(jj), std::abs(ii + jj)});
      if (dist > rings) continue;
      h.particles.push_back(
          {.x = ox + (2 * ii + jj) * a, .y = oy + std::sqrt(3.0) * jj * a, .radius = kR});
      h.ring.push_back(dist);
      h.i.push_back(ii);
      h.j.push_back(jj);
    }
  }
  return h;
}

inline ImpactSpec spec_of(const std::string& target) {
  ImpactSpec s;
  s.enabled = true;
  s.target = target;
  s.direction = "center";
  s.u_impact = 1;
  return s;
}

// Arbitrary units: the target and direction rules do not use them (the
// mass rule does: its tests pass the packing's own, compute_units).
inline const Units kUnits{.l0 = 10, .g_bar = 1e-5, .t0 = 1000, .v0 = 0.01, .sigma0 = 1, .m_bar = 1};

inline std::string error_of(const ImpactSpec& spec, const World& w, const Units& units = kUnits) {
  try {
    plan_impact(spec, w, units);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

inline void expect_contains(const std::string& msg, const std::string& part) {
  ASSERT_FALSE(msg.empty()) << "accepted";
  EXPECT_NE(msg.find(part), std::string::npos) << msg << "\nlacks: " << part;
}

}  // namespace rubble::impact_test
