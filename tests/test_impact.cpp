// test_impact.cpp — rubble::plan_impact's targets (impact.cpp) on hand-built
// packings whose answer is known: by id, by "surface particle at polar angle
// A" (with a diameter or a mass), by "boulder of diameter D" and by
// "interior particle nearest point P"; and the refusals. Caged interior
// targets, the local chain, directions and magnitude: test_impact_chain.cpp.
#include "test_impact_util.hpp"

namespace rubble {
namespace {

using namespace impact_test;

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
  const StateView s = w.state();
  const Units units = compute_units(s.x, s.y, s.radius, s.mass, w.def().gravitational_constant);
  const double m_small = 0.125 / ((36 + 0.125) / 37);
  ImpactSpec spec = spec_of("surface");
  spec.polar_angle_deg = 0;
  spec.u_impact = 10;
  spec.mass_over_mean = m_small * 1.04;  // inside the tolerance
  ImpactPlan plan = plan_impact(spec, w, units);
  EXPECT_EQ(plan.target, outer);
  // The plan states the mass and the nondimensional momentum M u_impact.
  expect_contains(plan.description, "M = 0.128 m_bar, momentum 1.28");
  spec.mass_over_mean = m_small * 1.06;  // outside it: no particle has that mass
  expect_contains(error_of(spec, w, units), "no particle matches");
  // A 10 m particle: the nearest polar angle with one on the surface.
  spec.mass_over_mean = 1;
  plan = plan_impact(spec, w, units);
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

TEST(ImpactTarget, EmptyWorldIsRefused) {
  const World w = make_world({});
  EXPECT_THROW(plan_impact(spec_of("surface"), w, kUnits), Error);
}

}  // namespace
}  // namespace rubble
