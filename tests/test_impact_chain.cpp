// test_impact_chain.cpp — rubble::plan_impact, contact_cage and
// chain_direction (impact.cpp) where the contacts matter: interior targets
// caged by their contacts, the local chain of a straight loaded chain and
// "on_chain"; the direction toward the centre of mass, at an absolute angle
// and at an angle to the local chain; the magnitude in v0 units or in m/s.
#include "test_impact_util.hpp"

namespace rubble {
namespace {

using namespace impact_test;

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

}  // namespace
}  // namespace rubble
