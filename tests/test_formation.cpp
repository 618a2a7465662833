// test_formation.cpp — rubble::form_aggregate (formation.cpp): a small
// bi-disperse aggregate formed by gravitational collapse (paper Sec. 3.1)
// reaches the static criterion (KE < 1e-6 |U0| and the load-bearing network
// unchanged), relaxed at the true modulus, without deep overlaps, with a
// plausible filling fraction and coordination; and the same seed forms the
// same aggregate.
//
// Settings: the default [formation] protocol, so that the product's protocol
// is what is tested; only N is small. The collapse time t_ff ~ sqrt(r^3/GM)
// hardly depends on N at fixed density (~6400 s here) and dt follows from the
// Hertz time of the smallest pair, so a formation takes ~75k steps whatever
// N; the cost per step grows with N, and N = 60 takes ~0.6 s.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "rubble/aggregate.hpp"
#include "rubble/analysis.hpp"
#include "rubble/scenario.hpp"
#include "rubble/units.hpp"
#include "rubble/world.hpp"

namespace rubble {
namespace {

std::string formation_text(int count, int seed) {
  return "[scenario]\nseed = " + std::to_string(seed) +
         "\n[particles]\ndistribution = \"bidisperse\"\ncount = " + std::to_string(count) +
         "\ndiameters = [5.0, 10.0]\n";
}

struct Formed {
  Scenario scenario;
  FormationReport report;
  std::set<std::string> phases;  // seen by the progress callback
  bool progress_finite = true;
  World world;
};

Formed form(int count, int seed, const std::string& extra = "") {
  Scenario sc = parse_scenario(formation_text(count, seed) + extra, "/x/formation.toml");
  FormationReport rep;
  std::set<std::string> phases;
  bool finite = true;
  World w = form_aggregate(sc, 1, rep, [&](const FormationStatus& st) {
    phases.insert(st.phase);
    finite = finite && std::isfinite(st.ke_ratio) && st.ke_ratio >= 0;
  });
  return {std::move(sc), std::move(rep), std::move(phases), finite, std::move(w)};
}

std::string joined(const std::vector<std::string>& log) {
  std::string s;
  for (const std::string& l : log) s += "  " + l + "\n";
  return s;
}

// Every settling phase ended on the static criterion, none at its time
// limit (settle() logs "static after" or "stopped at the time limit").
void expect_static(const FormationReport& rep) {
  const std::string log = joined(rep.log);
  EXPECT_EQ(log.find("stopped at the time limit"), std::string::npos) << log;
  EXPECT_NE(log.find("collapse (soft): static after"), std::string::npos) << log;
  EXPECT_NE(log.find("relax: static after"), std::string::npos) << log;
  EXPECT_TRUE(rep.reached_static) << log;
}

// The checks of one formation, each a function so that a single
// formation serves them all (CTest runs every test in its own process).
constexpr int kCount = 60;

void check_reaches_the_static_criterion(const Formed& formed) {
  const FormationReport& rep = formed.report;
  expect_static(rep);
  ASSERT_GT(rep.initial_potential, 0);
  EXPECT_GT(rep.steps, 0);
  // Static: KE below the threshold also after the drag is removed, in the
  // report and recomputed from the world handed back.
  const double threshold = formed.scenario.formation.ke_threshold;
  ASSERT_EQ(threshold, 1e-6);
  EXPECT_LT(rep.final_ke_ratio, threshold) << joined(rep.log);
  EXPECT_LT(formed.world.kinetic_energy() / rep.initial_potential, threshold);
  // The progress callback saw the phases, with sane numbers.
  EXPECT_TRUE(formed.phases.count("collapse (soft)"));
  EXPECT_TRUE(formed.phases.count("relax"));
  EXPECT_TRUE(formed.progress_finite);
}

void check_ends_with_the_true_parameters(const Formed& formed) {
  // The speed-ups (soft modulus, drag) are undone: the final packing has
  // the true modulus and no drag, and its particles are the drawn ones.
  const World& w = formed.world;
  EXPECT_EQ(w.def().material.youngs_modulus, 5e9);
  EXPECT_EQ(w.def().effects.viscous_damping, 0.0);
  ASSERT_EQ(w.size(), kCount);
  const StateView s = w.state();
  EXPECT_EQ(std::count(s.radius.begin(), s.radius.end(), 2.5), kCount / 2);
  EXPECT_EQ(std::count(s.radius.begin(), s.radius.end(), 5.0), kCount / 2);
  // Numbered in space (spatial_order, as the last step): the order of the
  // handed-back world is already the spatial one.
  const std::vector<std::int32_t> order = spatial_order(s);
  for (std::size_t k = 0; k < order.size(); ++k) {
    EXPECT_EQ(order[k], static_cast<std::int32_t>(k)) << "position " << k;
  }
}

void check_no_deep_overlaps_no_escaped_particles(const Formed& formed) {
  const World& w = formed.world;
  const StateView s = w.state();
  // Hertz overlaps under the aggregate's own weight are ~1e-6 of the
  // smaller radius (measured); a contact left as compressed as at the soft
  // collapse modulus (E x 1e-5: overlap x 1e5^(2/3) ~ 2000) would be
  // ~2e-3. 1e-4 separates the two.
  double worst = 0;
  for (const Contact& c : w.contacts()) {
    const double r_min =
        std::min(s.radius[static_cast<std::size_t>(c.i)], s.radius[static_cast<std::size_t>(c.j)]);
    worst = std::max(worst, c.overlap / r_min);
  }
  EXPECT_LT(worst, 1e-4);
  // Every particle is within 1.5 aggregate radii of the COM (the radius of
  // a disk of the particles' area at a filling of 0.7).
  const auto [cx, cy] = centre_of_mass(s);
  double area = 0;
  for (std::size_t k = 0; k < s.size(); ++k) {
    area += s.radius[k] * s.radius[k];  // / pi, cancels below
  }
  const double radius = std::sqrt(area / 0.7);
  for (std::size_t k = 0; k < s.size(); ++k) {
    EXPECT_LT(std::hypot(s.x[k] - cx, s.y[k] - cy), 1.5 * radius) << "particle " << k;
  }
}

void check_filling_fraction_and_coordination(const Formed& formed) {
  const World& w = formed.world;
  const StateView s = w.state();
  const Units units = compute_units(s.x, s.y, s.radius, s.mass, w.def().gravitational_constant);
  const StructureReport r = analyze_structure(
      {s.x, s.y, s.radius, s.mass, s.inertia, s.omega, s.torque, w.contacts(), units}, {});
  // The paper's N = 3000 aggregates have 0.75-0.79 and Z slightly above 3.
  // At N = 60 a third of the particles are on the boundary and the range is
  // wider: measured 0.75-0.82 and Z = 2.63-2.83 over 15 formations with
  // N = 40..80. A collapse that never happened (fill ~0.45), an exploded
  // packing (Z ~ 0) or one crushed into overlaps (fill > 0.9, Z ~ 6) fails.
  EXPECT_GT(r.filling_fraction, 0.70);
  EXPECT_LT(r.filling_fraction, 0.86);
  EXPECT_GT(r.coordination_no_rattlers, 2.4);
  EXPECT_LT(r.coordination_no_rattlers, 3.6);
  // Rattlers (fewer than 2 contacts): measured 1-10% at these sizes.
  EXPECT_LE(r.rattlers, kCount / 6);
}

TEST(Formation, SmallBidisperseAggregateIsStatic) {
  const Formed formed = form(kCount, 2);
  {
    SCOPED_TRACE("static criterion");
    check_reaches_the_static_criterion(formed);
  }
  {
    SCOPED_TRACE("true parameters");
    check_ends_with_the_true_parameters(formed);
  }
  {
    SCOPED_TRACE("overlaps, escaped particles");
    check_no_deep_overlaps_no_escaped_particles(formed);
  }
  {
    SCOPED_TRACE("filling fraction, coordination");
    check_filling_fraction_and_coordination(formed);
  }
}

TEST(Formation, SameSeedSameAggregate) {
  // N = 40 (seed 2 is static), the cheapest size the protocol allows.
  const Formed a = form(40, 2), b = form(40, 2);
  EXPECT_EQ(a.world.state_hash(), b.world.state_hash());
  EXPECT_EQ(a.report.steps, b.report.steps);
  EXPECT_EQ(a.report.log, b.report.log);
}

// Every seed, not one chosen: small formations used to end the relax phase
// at its time limit (then 0.1 t_ff) with KE/|U0| = 1e-5..7e-5 in about one
// case in four (N = 40 seed 3, N = 60 seed 5, N = 80 seeds 2 and 3). The
// energy was all in rattlers: a particle perched on one neighbour beyond the
// angle rolling resistance holds (tan = 0.525 beta r_eff / r_i, ~16 deg for
// a 5 m on a 10 m particle) rolls off slowly in the weak surface gravity
// g_s = G M / R^2. That time, sqrt(d_max / g_s) ~ 1700 s, does not shrink
// with N as t_ff does, so the relax cap is now max(0.1 t_ff, 3 of them),
// and a packing that regains kinetic energy from rest is relaxed again.
// Seeds 1-4 hold both known cases (seed 3 hit the cap; seed 1 crossed the
// threshold after the drag was removed); each formation costs ~1 s.
TEST(Formation, EverySeedReachesTheStaticCriterion) {
  for (int seed = 1; seed <= 4; ++seed) {
    SCOPED_TRACE("N = 40, seed " + std::to_string(seed));
    const Formed f = form(40, seed);
    expect_static(f.report);
    EXPECT_LT(f.report.final_ke_ratio, 1e-6) << joined(f.report.log);
  }
}

// [formation] collapse_friction / collapse_shape_beta: the collapse, the
// stiffening and a first relaxation run with them, then the material's
// values are restored and the packing relaxed again, so the aggregate ends
// static with the true parameters. Without rolling resistance while it
// forms the packing is at least as well connected (measured N = 3000:
// Z 3.13 against 2.77 at the full beta; here at N = 60 the difference is
// within the scatter of one packing, so only the protocol is asserted).
TEST(Formation, CollapseContactPropertiesAreRestoredBeforeTheEnd) {
  const Formed f =
      form(kCount, 2, "[formation]\ncollapse_shape_beta = 0.0\ncollapse_friction = 0.5\n");
  const std::string log = joined(f.report.log);
  EXPECT_NE(log.find("relax (collapse contacts): static after"), std::string::npos) << log;
  expect_static(f.report);
  EXPECT_EQ(f.world.def().material.shape_beta, f.scenario.material.shape_beta);
  EXPECT_EQ(f.world.def().material.friction, f.scenario.material.friction);
  EXPECT_LT(f.report.final_ke_ratio, 1e-6) << log;
}

// [formation] relax_shape_beta alone: the collapse at the material's beta,
// the first relaxation at its own, then the material's restored. (At beta 0
// this N = 60 packing, jammed loose at beta 0.8, keeps rearranging past the
// phase's time cap: 0.3 settles.)
TEST(Formation, FirstRelaxationRunsWithItsOwnRollingResistance) {
  const Formed f = form(kCount, 2, "[formation]\nrelax_shape_beta = 0.3\n");
  const std::string log = joined(f.report.log);
  EXPECT_NE(log.find("relax (collapse contacts): static after"), std::string::npos) << log;
  expect_static(f.report);
  EXPECT_EQ(f.world.def().material.shape_beta, f.scenario.material.shape_beta);
}

// [formation] viscous_damping_t_ff: the collapse's drag in units of 1/t_ff,
// so one value means the same on aggregates of every size (a lighter drag,
// 0.3/t_ff, raised Z by 0.05 at N = 3000: bench/results). The setup line
// states t_ff and the drag; every later phase's drag is a multiple of it.
double drag_times_t_ff(const Formed& f) {
  const std::string log = joined(f.report.log);
  const auto at = log.find("t_ff = ");
  EXPECT_NE(at, std::string::npos) << log;
  double t_ff = 0, drag = 0;
  EXPECT_EQ(std::sscanf(log.c_str() + at, "t_ff = %lf s, drag %lf", &t_ff, &drag), 2) << log;
  return drag * t_ff;
}

TEST(Formation, DragInFreeFallTimes) {
  // The printed figures have 3-4 digits.
  EXPECT_NEAR(drag_times_t_ff(form(40, 2)), 1.0, 2e-3);
  const Formed light = form(40, 2, "[formation]\nviscous_damping_t_ff = 0.3\n");
  EXPECT_NEAR(drag_times_t_ff(light), 0.3, 1e-3);
  expect_static(light.report);
}

}  // namespace
}  // namespace rubble
