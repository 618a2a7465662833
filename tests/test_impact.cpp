// test_impact.cpp — rubble::plan_impact and rubble::chain_direction
// (impact.cpp) on hand-built packings whose answer is known: the target by
// id, by "surface particle at polar angle A", by "boulder of diameter D" and
// by "interior particle nearest point P" (with and without on_chain); the
// direction toward the centre of mass, at an absolute angle, and at an angle
// to the local force chain of a straight loaded chain; the magnitude in v0
// units or in m/s; and the refusals.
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

namespace rubble {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kR = 5.0;  // radius of the 10 m particles (m)

double deg(double a) {
  return a * kPi / 180;
}

// A world of the given particles, no gravity (the rules are geometric or
// read the contact forces; no physics needed beyond one contact pass).
World make_world(const std::vector<ParticleDef>& particles) {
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
World loaded_world(const std::vector<ParticleDef>& particles) {
  World w = make_world(particles);
  w.step();
  return w;
}

void centre_of_mass(const World& w, double& cx, double& cy) {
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

HexPatch hex_patch(int rings, double ox, double oy) {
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

ImpactSpec spec_of(const std::string& target) {
  ImpactSpec s;
  s.enabled = true;
  s.target = target;
  s.direction = "center";
  s.u_impact = 1;
  return s;
}

// Arbitrary units: the target and direction rules do not use them.
const Units kUnits{.l0 = 10, .g_bar = 1e-5, .t0 = 1000, .v0 = 0.01, .sigma0 = 1, .m_bar = 1};

std::string error_of(const ImpactSpec& spec, const World& w) {
  try {
    plan_impact(spec, w, kUnits);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

void expect_contains(const std::string& msg, const std::string& part) {
  ASSERT_FALSE(msg.empty()) << "accepted";
  EXPECT_NE(msg.find(part), std::string::npos) << msg << "\nlacks: " << part;
}

// --- targets ---------------------------------------------------------------------

TEST(ImpactTarget, ById) {
  const HexPatch h = hex_patch(3, 0, 0);
  const World w = make_world(h.particles);
  ImpactSpec spec = spec_of("id");
  for (int id : {0, 17, 36}) {
    spec.id = id;
    EXPECT_EQ(plan_impact(spec, w, kUnits).target, id);
  }
  // Out of range: the message names the id and the particle count.
  spec.id = 37;
  const std::string msg = error_of(spec, w);
  expect_contains(msg, "id = 37");
  expect_contains(msg, "37 particles");
  spec.id = -1;
  EXPECT_THROW(plan_impact(spec, w, kUnits), Error);
}

TEST(ImpactTarget, SurfaceParticleAtAPolarAngle) {
  // Offset far from the origin: the polar angle is about the COM.
  const HexPatch h = hex_patch(3, 1000, -500);
  const World w = make_world(h.particles);
  ImpactSpec spec = spec_of("surface");
  // Rays through lattice sites of the outer ring: the corners at 0 and 60
  // deg, the corner at -120 deg and the edge site (2, 1) at atan(sqrt3/5).
  struct Case {
    double angle;
    int i, j;
  };
  const Case cases[] = {{0, 3, 0},
                        {60, 0, 3},
                        {-120, 0, -3},
                        {std::atan2(std::sqrt(3.0), 5.0) * 180 / kPi, 2, 1},
                        {180, -3, 0}};
  for (const Case& c : cases) {
    spec.polar_angle_deg = c.angle;
    EXPECT_EQ(plan_impact(spec, w, kUnits).target, h.index(c.i, c.j)) << c.angle << " deg";
  }
  // At every angle the target is on the outer ring (never an interior
  // particle, though the ray crosses up to three of them first) and its disk
  // is crossed by the ray. Angles in 0.5 deg steps, offset by 0.25 deg.
  double cx, cy;
  centre_of_mass(w, cx, cy);
  const StateView s = w.state();
  for (int k = 0; k < 720; ++k) {
    const double a = -180 + 0.25 + 0.5 * k;
    spec.polar_angle_deg = a;
    const int t = plan_impact(spec, w, kUnits).target;
    ASSERT_GE(t, 0);
    const auto q = static_cast<std::size_t>(t);
    EXPECT_EQ(h.ring[q], 3) << a << " deg chose particle " << t << " on ring " << h.ring[q];
    const double dx = s.x[q] - cx, dy = s.y[q] - cy;
    const double along = dx * std::cos(deg(a)) + dy * std::sin(deg(a));
    const double across = std::fabs(-dx * std::sin(deg(a)) + dy * std::cos(deg(a)));
    EXPECT_GT(along, 0) << a;
    EXPECT_LE(across, kR) << a << " deg: the ray misses particle " << t;
  }
}

TEST(ImpactTarget, SurfaceParticleOfAGivenDiameter) {
  // The outer ring at 0 deg is a 5 m particle; with diameter = 5 it is
  // chosen, with diameter = 20 nothing matches.
  HexPatch h = hex_patch(3, 0, 0);
  const int outer = h.index(3, 0);
  h.particles[static_cast<std::size_t>(outer)].radius = 2.5;
  const World w = make_world(h.particles);
  ImpactSpec spec = spec_of("surface");
  spec.polar_angle_deg = 0;
  spec.diameter = 5;
  EXPECT_EQ(plan_impact(spec, w, kUnits).target, outer);
  spec.diameter = 20;
  expect_contains(error_of(spec, w), "no particle matches");
}

// The size of a continuous distribution is named by mass: the paper's
// power-law impact strikes "a surface particle (M = 3.84 m_bar)". On the
// 37-particle patch with one 5 m particle on the outer ring at 0 deg, that
// particle has M = (1/8) / ((36 + 1/8) / 37) = 0.128 m_bar and the 10 m
// ones 1.024 m_bar; the match is within 5% (kImpactMassTolerance).
TEST(ImpactTarget, SurfaceParticleOfAGivenMass) {
  HexPatch h = hex_patch(3, 0, 0);
  const int outer = h.index(3, 0);
  h.particles[static_cast<std::size_t>(outer)].radius = 2.5;
  const World w = make_world(h.particles);
  const double m_small = 0.125 / ((36 + 0.125) / 37);
  ImpactSpec spec = spec_of("surface");
  spec.polar_angle_deg = 0;
  spec.u_impact = 10;
  spec.mass_over_mean = m_small * 1.04;  // inside the tolerance
  ImpactPlan plan = plan_impact(spec, w, kUnits);
  EXPECT_EQ(plan.target, outer);
  // The plan states the mass and the nondimensional momentum M u_impact.
  expect_contains(plan.description, "M = 0.128 m_bar, momentum 1.28");
  spec.mass_over_mean = m_small * 1.06;  // outside it: no particle has that mass
  expect_contains(error_of(spec, w), "no particle matches");
  // A 10 m particle: the nearest polar angle with one on the surface.
  spec.mass_over_mean = 1;
  plan = plan_impact(spec, w, kUnits);
  EXPECT_NE(plan.target, outer);
  EXPECT_DOUBLE_EQ(w.state().radius[static_cast<std::size_t>(plan.target)], kR);
  expect_contains(plan.description, "nearest to 0.0 deg with M = 1 m_bar (+-5%)");
}

// A 10 m hexagonal patch (19 particles, ids 0..18) with, on top at 90
// deg, a 10 m particle (id 19) enclosed by a closed ring of ten
// overlapping 5 m ones (ids 20..29; centres 7.5 m out, 36 deg apart, one
// at the top: neighbours 4.6 m apart overlap, so every path out of the
// enclosed particle crosses the ring). The COM lies inside the patch.
constexpr int kEnclosed = 19, kRingTop = 20;

std::vector<ParticleDef> enclosed_packing() {
  std::vector<ParticleDef> p = hex_patch(2, 0, 0).particles;
  const double top = 2 * std::sqrt(3.0) * 0.5 * 2 * kR * (1 - 1e-3);  // patch's top centre
  const double cy = top + kR + 2 * 2.5 + kR;
  p.push_back({.x = 0, .y = cy, .radius = kR});
  for (int k = 0; k < 10; ++k) {
    const double a = deg(90 + 36.0 * k);
    p.push_back({.x = 7.5 * std::cos(a), .y = cy + 7.5 * std::sin(a), .radius = 2.5});
  }
  return p;
}

TEST(ImpactTarget, SurfaceParticleIsNeverAnEnclosedOne) {
  const World w = make_world(enclosed_packing());
  ImpactSpec spec = spec_of("surface");
  for (int k = 0; k < 360; ++k) {
    spec.polar_angle_deg = -180 + 0.5 + k;
    const int t = plan_impact(spec, w, kUnits).target;
    EXPECT_NE(t, kEnclosed) << spec.polar_angle_deg << " deg chose the enclosed particle";
  }
  // At 90 deg the ray leaves through the ring's top particle.
  spec.polar_angle_deg = 90;
  EXPECT_EQ(plan_impact(spec, w, kUnits).target, kRingTop);
}

// With `diameter`, the surface rule must still pick a surface particle: at
// 90 deg the outermost particle on the ray is the ring's 5 m top particle,
// and a rule filtering the candidates by diameter would pick the enclosed
// 10 m particle 19 under it. The rule takes the nearest polar angle whose
// surface particle has the diameter: one of the patch's 10 m particles
// beside the ring, and the same particle the plain rule picks there.
TEST(ImpactTarget, SurfaceParticleOfAGivenDiameterIsOnTheSurface) {
  const World w = make_world(enclosed_packing());
  ImpactSpec spec = spec_of("surface");
  spec.polar_angle_deg = 90;
  spec.diameter = 10;
  const ImpactPlan plan = plan_impact(spec, w, kUnits);
  EXPECT_NE(plan.target, kEnclosed);
  EXPECT_DOUBLE_EQ(w.state().radius[static_cast<std::size_t>(plan.target)], kR);
  expect_contains(plan.description, "nearest to 90.0 deg");
  // It is a surface particle: the plain rule at its own polar angle picks it.
  const StateView s = w.state();
  const auto [cx, cy] = rubble::centre_of_mass(s);
  const auto t = static_cast<std::size_t>(plan.target);
  ImpactSpec plain = spec_of("surface");
  plain.polar_angle_deg = std::atan2(s.y[t] - cy, s.x[t] - cx) * 180 / std::numbers::pi;
  EXPECT_EQ(plan_impact(plain, w, kUnits).target, plan.target);
}

TEST(ImpactTarget, BoulderOfADiameter) {
  // A 10 m patch with a 40 m and a 20 m boulder resting on it.
  HexPatch h = hex_patch(2, 0, 0);
  const int b40 = static_cast<int>(h.particles.size());
  h.particles.push_back({.x = 0, .y = 4 * std::sqrt(3.0) * kR + 20 + kR, .radius = 20});
  const int b20 = b40 + 1;
  h.particles.push_back({.x = 4 * kR + 10 + kR, .y = 0, .radius = 10});
  const World w = make_world(h.particles);
  ImpactSpec spec = spec_of("boulder");
  spec.boulder_diameter = 40;
  EXPECT_EQ(plan_impact(spec, w, kUnits).target, b40);
  spec.boulder_diameter = 20;
  EXPECT_EQ(plan_impact(spec, w, kUnits).target, b20);
  // Within 1% (README): 40.3 m is the 40 m boulder, 41 m (2.5%) is none.
  spec.boulder_diameter = 40.3;
  EXPECT_EQ(plan_impact(spec, w, kUnits).target, b40);
  spec.boulder_diameter = 41;
  expect_contains(error_of(spec, w), "no boulder of diameter 41");
  spec.boulder_diameter = 50;
  expect_contains(error_of(spec, w), "no boulder of diameter 50");
}

TEST(ImpactTarget, InteriorParticleNearestAPoint) {
  const HexPatch h = hex_patch(3, -300, 200);
  const World w = make_world(h.particles);
  ImpactSpec spec = spec_of("interior");
  spec.min_contacts = 0;  // no contacts here: the cage rule has its own tests
  // The point is measured from the COM (here the central particle's centre).
  spec.point[0] = spec.point[1] = 0;
  EXPECT_EQ(plan_impact(spec, w, kUnits).target, h.index(0, 0));
  // Near lattice (1, 1), at x = 3a, y = sqrt3 a, a = the half spacing.
  const double a = 0.5 * h.spacing;
  spec.point[0] = 3 * a + 1.5;
  spec.point[1] = std::sqrt(3.0) * a - 2.0;
  EXPECT_EQ(plan_impact(spec, w, kUnits).target, h.index(1, 1));
  // Far outside: the nearest particle, on the boundary.
  spec.point[0] = -1000;
  spec.point[1] = 0;
  EXPECT_EQ(plan_impact(spec, w, kUnits).target, h.index(-3, 0));
}

TEST(ImpactTarget, InteriorParticleOfAGivenDiameter) {
  // Lattice (1, 0) is a 5 m particle: with diameter = 5 a point next to
  // the centre picks it, with diameter = 10 the central particle.
  HexPatch h = hex_patch(3, 0, 0);
  const int small = h.index(1, 0);
  h.particles[static_cast<std::size_t>(small)].radius = 2.5;
  const World w = make_world(h.particles);
  ImpactSpec spec = spec_of("interior");
  spec.min_contacts = 0;  // no contacts here: the cage rule has its own tests
  spec.point[0] = 1;      // nearest the central particle
  spec.diameter = 5;
  EXPECT_EQ(plan_impact(spec, w, kUnits).target, small);
  spec.diameter = 10;
  EXPECT_EQ(plan_impact(spec, w, kUnits).target, h.index(0, 0));
  spec.diameter = 7;
  expect_contains(error_of(spec, w), "no particle matches");
}

// --- caged interior targets --------------------------------------------------------

// A loaded hexagonal patch (neighbours overlap, so every inner particle has
// six contacts) without the central particle's neighbours at the given
// lattice offsets; returns the world and the central particle's id.
World patch_without(const std::vector<std::pair<int, int>>& removed, int& centre) {
  const HexPatch h = hex_patch(2, 0, 0);
  std::vector<ParticleDef> kept;
  for (std::size_t k = 0; k < h.particles.size(); ++k) {
    const bool drop = std::find(removed.begin(), removed.end(),
                                std::pair<int, int>{h.i[k], h.j[k]}) != removed.end();
    if (drop) continue;
    if (h.i[k] == 0 && h.j[k] == 0) centre = static_cast<int>(kept.size());
    kept.push_back(h.particles[k]);
  }
  return loaded_world(kept);
}

// Lattice neighbours of (0, 0) by direction: (1,0) 0 deg, (0,1) 60, (-1,1)
// 120, (-1,0) 180, (0,-1) 240, (1,-1) 300.
TEST(ContactCage, CountsContactsAndTheLargestGap) {
  int centre = -1;
  const World all = patch_without({}, centre);
  ContactCage c = contact_cage(all, centre);
  EXPECT_EQ(c.contacts, 6);
  EXPECT_NEAR(c.largest_gap, deg(60), 1e-9);
  // Three contacts at 0, 120, 240 deg: caged with gaps of 120 deg.
  const World tri = patch_without({{0, 1}, {-1, 0}, {1, -1}}, centre);
  c = contact_cage(tri, centre);
  EXPECT_EQ(c.contacts, 3);
  EXPECT_NEAR(c.largest_gap, deg(120), 1e-9);
  // Three contacts at 0, 60, 120 deg: the lower half-plane is free.
  const World fan = patch_without({{-1, 0}, {0, -1}, {1, -1}}, centre);
  c = contact_cage(fan, centre);
  EXPECT_EQ(c.contacts, 3);
  EXPECT_NEAR(c.largest_gap, deg(240), 1e-9);
  // Two opposite contacts: a gap of exactly 180 deg (not caged).
  const World line = patch_without({{0, 1}, {-1, 1}, {0, -1}, {1, -1}}, centre);
  c = contact_cage(line, centre);
  EXPECT_EQ(c.contacts, 2);
  EXPECT_NEAR(c.largest_gap, deg(180), 1e-9);
  // No contact, one contact: no cage at all.
  EXPECT_NEAR(contact_cage(make_world({{.x = 0, .y = 0, .radius = kR}}), 0).largest_gap, 2 * kPi,
              0);
}

// The rule of scenarios/README.md "Choosing particle II": the nearest
// particle with >= min_contacts contacts and no free half-plane.
TEST(ImpactTarget, InteriorSkipsParticlesWithAFreeHalfPlane) {
  for (const auto& removed : std::vector<std::vector<std::pair<int, int>>>{
           {{0, 1}, {-1, 1}, {0, -1}, {1, -1}},  // two collinear contacts (a typical chain link)
           {{-1, 0}, {0, -1}, {1, -1}}}) {       // three contacts in a half-plane
    int centre = -1;
    const World w = patch_without(removed, centre);
    const StateView s = w.state();
    double cx, cy;
    centre_of_mass(w, cx, cy);
    const auto c = static_cast<std::size_t>(centre);
    ImpactSpec spec = spec_of("interior");
    spec.point[0] = s.x[c] - cx;
    spec.point[1] = s.y[c] - cy;
    spec.min_contacts = 0;
    EXPECT_EQ(plan_impact(spec, w, kUnits).target, centre);
    spec.min_contacts = 3;
    const int t = plan_impact(spec, w, kUnits).target;
    EXPECT_NE(t, centre);
    const ContactCage tc = contact_cage(w, t);
    EXPECT_GE(tc.contacts, 3);
    EXPECT_LT(tc.largest_gap, kPi);
    // ... and it is the nearest such particle.
    const auto tt = static_cast<std::size_t>(t);
    const double dt = std::hypot(s.x[tt] - s.x[c], s.y[tt] - s.y[c]);
    for (int k = 0; k < w.size(); ++k) {
      const ContactCage kc = contact_cage(w, k);
      if (kc.contacts < 3 || !(kc.largest_gap < kPi)) continue;
      const auto q = static_cast<std::size_t>(k);
      EXPECT_GE(std::hypot(s.x[q] - s.x[c], s.y[q] - s.y[c]), dt - 1e-9) << k;
    }
    // Asking for more contacts than anyone has: a clear refusal.
    spec.min_contacts = 7;
    expect_contains(error_of(spec, w), "no particle matches");
  }
}

// --- a straight loaded chain --------------------------------------------------------

// Seven 10 m particles in a straight line at kChainAngle, each pair
// overlapping by 1e-3 m (F ~ 1.8e5 N); one side particle pressed on the
// middle one (k = 3) perpendicular to the chain by `side_overlap`; a row
// of seven unloaded particles (0.5 m gaps) beside the chain on the other
// side; and four weakly touching pairs (overlaps 1-4e-5 m, F < 1.5e3 N) far
// out, which put the COM off the chain line (ahead along the chain, on the
// row's side) and give the "above the median |sum f.r|" rule particles
// to leave out.
constexpr double kChainAngle = 25.0;  // deg
constexpr int kChainMiddle = 3;
constexpr int kFirstRow = 7;    // ids 7..13: the unloaded row
constexpr int kSideId = 14;     // the side particle
constexpr int kFirstPair = 15;  // ids 15..22: the weak pairs

std::vector<ParticleDef> chain_packing(double side_overlap) {
  const double ux = std::cos(deg(kChainAngle)), uy = std::sin(deg(kChainAngle));
  const double wx = -uy, wy = ux;  // perpendicular, anticlockwise
  const double s = 2 * kR - 1e-3;
  std::vector<ParticleDef> p;
  for (int k = 0; k < 7; ++k) p.push_back({.x = k * s * ux, .y = k * s * uy, .radius = kR});
  const double row = 2 * kR + 0.5;
  for (int k = 0; k < 7; ++k) {
    p.push_back({.x = k * (2 * kR + 0.5) * ux + row * wx,
                 .y = k * (2 * kR + 0.5) * uy + row * wy,
                 .radius = kR});
  }
  const double mx = kChainMiddle * s * ux, my = kChainMiddle * s * uy;
  const double side = 2 * kR - side_overlap;
  p.push_back({.x = mx - side * wx, .y = my - side * wy, .radius = kR});
  for (int k = 0; k < 4; ++k) {
    const double bx = mx + (60 + 30 * k) * ux + 60 * wx, by = my + (60 + 30 * k) * uy + 60 * wy;
    const double gap = 2 * kR - 1e-5 * (k + 1);
    p.push_back({.x = bx, .y = by, .radius = kR});
    p.push_back({.x = bx + gap * wx, .y = by + gap * wy, .radius = kR});
  }
  return p;
}

// |cross| of two unit vectors: the sine of the angle between them.
double sin_between(const double a[2], double bx, double by) {
  return std::fabs(a[0] * by - a[1] * bx);
}

TEST(ChainDirection, AlongAStraightLoadedChainTowardTheCom) {
  const World w = loaded_world(chain_packing(3e-4));
  ASSERT_EQ(w.contacts().size(), 6u + 1u + 4u);
  const double ux = std::cos(deg(kChainAngle)), uy = std::sin(deg(kChainAngle));
  double cx, cy;
  centre_of_mass(w, cx, cy);
  const StateView s = w.state();
  // Every chain particle's axis is the chain line: the fabric of the
  // middle one also has the weaker perpendicular side contact (3e-4 m, 16%
  // of the chain force), which must not tilt it. In the one 1e-5 s step the
  // side push gives the middle particle a sideways speed ~2e-7 m/s, whose
  // tangential dashpot force (~1 N, 1e-5 of fn) tilts the fabric of its
  // neighbours by ~1e-6 rad: 1e-5 rad is the tolerance.
  for (int k = 1; k < 6; ++k) {
    double axis[2];
    chain_direction(w, k, axis);
    EXPECT_NEAR(std::hypot(axis[0], axis[1]), 1, 1e-12);
    EXPECT_LT(sin_between(axis, ux, uy), 1e-5) << "particle " << k;
    // Oriented toward the COM, which lies ahead along +u.
    const auto q = static_cast<std::size_t>(k);
    EXPECT_GT(axis[0] * (cx - s.x[q]) + axis[1] * (cy - s.y[q]), 0) << k;
    EXPECT_GT(axis[0] * ux + axis[1] * uy, 0.999) << k;
  }
  // Unloaded: no chain (a zero vector).
  double none[2] = {1, 1};
  chain_direction(w, kFirstRow + 3, none);
  EXPECT_EQ(none[0], 0);
  EXPECT_EQ(none[1], 0);
}

TEST(ChainDirection, IsTheMostCompressiveDirection) {
  // A side contact pressed 3x deeper than the chain's (force 5.2x) makes
  // the perpendicular the most compressive direction of the middle particle.
  // Its chain neighbours pull symmetrically, so their tangential dashpot
  // forces cancel on the axis: 1e-6 rad is a generous tolerance.
  const World w = loaded_world(chain_packing(3e-3));
  double axis[2];
  chain_direction(w, kChainMiddle, axis);
  const double ux = std::cos(deg(kChainAngle)), uy = std::sin(deg(kChainAngle));
  EXPECT_LT(sin_between(axis, -uy, ux), 1e-6) << axis[0] << ", " << axis[1];
}

TEST(ImpactTarget, InteriorOnChainSkipsUnloadedParticles) {
  const World w = loaded_world(chain_packing(3e-4));
  double cx, cy;
  centre_of_mass(w, cx, cy);
  const StateView s = w.state();
  // The point is the centre of the unloaded row particle next to the
  // middle of the chain (from the COM).
  const auto r = static_cast<std::size_t>(kFirstRow + kChainMiddle);
  ImpactSpec spec = spec_of("interior");
  // The chain's middle particle has a free half-plane (two collinear chain
  // contacts and one side contact): this test is about on_chain alone.
  spec.min_contacts = 0;
  spec.point[0] = s.x[r] - cx;
  spec.point[1] = s.y[r] - cy;
  EXPECT_EQ(plan_impact(spec, w, kUnits).target, kFirstRow + kChainMiddle);
  // on_chain: |sum f.r| above the median of the 16 loaded particles (the
  // 8 weak-pair ones, the side one, the 7 chain ones), i.e. a chain
  // particle: the nearest is the middle one.
  spec.on_chain = true;
  EXPECT_EQ(plan_impact(spec, w, kUnits).target, kChainMiddle);
  // At a weak pair, on_chain still picks a chain particle (the nearest is
  // the end k = 6, the pairs lie ahead along the chain).
  const auto pair = static_cast<std::size_t>(kFirstPair);
  spec.point[0] = s.x[pair] - cx;
  spec.point[1] = s.y[pair] - cy;
  EXPECT_EQ(plan_impact(spec, w, kUnits).target, 6);
  spec.on_chain = false;
  EXPECT_EQ(plan_impact(spec, w, kUnits).target, kFirstPair);
  // Without any contact there is no chain to be on.
  spec.on_chain = true;
  const World loose = make_world(hex_patch(1, 0, 0).particles);
  expect_contains(error_of(spec, loose), "no contacts");
}

// --- directions ----------------------------------------------------------------------

TEST(ImpactDirection, TowardTheCentreOfMass) {
  const HexPatch h = hex_patch(3, 50, 20);
  const World w = make_world(h.particles);
  ImpactSpec spec = spec_of("id");
  spec.id = h.index(2, 1);  // at (5a, sqrt3 a) from the COM
  const ImpactPlan plan = plan_impact(spec, w, kUnits);
  const double len = std::hypot(5.0, std::sqrt(3.0));
  EXPECT_NEAR(plan.direction[0], -5.0 / len, 1e-12);
  EXPECT_NEAR(plan.direction[1], -std::sqrt(3.0) / len, 1e-12);
  // A particle exactly at the COM has no direction toward it (a lone
  // particle at the origin: the COM is exactly its centre).
  spec.id = 0;
  expect_contains(error_of(spec, make_world({{.x = 0, .y = 0, .radius = kR}})), "centre of mass");
}

TEST(ImpactDirection, AbsoluteAngle) {
  const World w = make_world(hex_patch(2, 0, 0).particles);
  ImpactSpec spec = spec_of("id");
  spec.id = 3;
  spec.direction = "angle";
  for (double a : {0.0, 135.0, -90.0, 300.0}) {
    spec.angle_deg = a;
    const ImpactPlan plan = plan_impact(spec, w, kUnits);
    EXPECT_NEAR(plan.direction[0], std::cos(deg(a)), 1e-12) << a;
    EXPECT_NEAR(plan.direction[1], std::sin(deg(a)), 1e-12) << a;
  }
}

TEST(ImpactDirection, AtAnAngleToTheLocalChain) {
  // The paper's cases b, c, d: 0, -60 and -90 deg to the chain through the
  // target (scenarios/paper/interior_*.toml), measured anticlockwise from
  // the chain axis oriented toward the COM (+u here). The middle particle
  // is loaded symmetrically (see IsTheMostCompressiveDirection): 1e-6.
  const World w = loaded_world(chain_packing(3e-4));
  ImpactSpec spec = spec_of("id");
  spec.id = kChainMiddle;
  spec.direction = "chain";
  for (double a : {0.0, -60.0, -90.0, 60.0, 90.0}) {
    spec.angle_deg = a;
    const ImpactPlan plan = plan_impact(spec, w, kUnits);
    EXPECT_NEAR(plan.direction[0], std::cos(deg(kChainAngle + a)), 1e-6) << a;
    EXPECT_NEAR(plan.direction[1], std::sin(deg(kChainAngle + a)), 1e-6) << a;
  }
  // An unloaded target has no local chain: refused, naming the particle.
  spec.id = kFirstRow;
  const std::string msg = error_of(spec, w);
  expect_contains(msg, "particle " + std::to_string(kFirstRow));
  expect_contains(msg, "no local force chain");
}

// --- magnitude -------------------------------------------------------------------------

TEST(ImpactMagnitude, VelocityUnitsOrMetresPerSecond) {
  // Units of the packing itself (rubble/units.hpp): v0 = l0 / t0 with l0
  // the mean diameter.
  const HexPatch h = hex_patch(3, 0, 0);
  const World w = make_world(h.particles);
  const StateView s = w.state();
  const Units units = compute_units(s.x, s.y, s.radius, s.mass, w.def().gravitational_constant);
  ASSERT_NEAR(units.l0, 2 * kR, 1e-12);
  ASSERT_NEAR(units.v0, units.l0 / units.t0, 1e-15);
  ImpactSpec spec = spec_of("id");
  spec.id = 5;
  spec.u_impact = 10;
  ImpactPlan plan = plan_impact(spec, w, units);
  EXPECT_DOUBLE_EQ(plan.speed, 10 * units.v0);
  EXPECT_DOUBLE_EQ(plan.u_impact, 10);
  // The paper's u = 10 <-> 0.05 m/s: given in m/s, u_impact follows.
  spec.u_impact = 0;
  spec.speed = 0.05;
  plan = plan_impact(spec, w, units);
  EXPECT_DOUBLE_EQ(plan.speed, 0.05);
  EXPECT_DOUBLE_EQ(plan.u_impact, 0.05 / units.v0);
  EXPECT_NE(plan.description.find("0.05 m/s"), std::string::npos) << plan.description;
}

TEST(ImpactTarget, EmptyWorldIsRefused) {
  const World w = make_world({});
  EXPECT_THROW(plan_impact(spec_of("surface"), w, kUnits), Error);
}

}  // namespace
}  // namespace rubble
