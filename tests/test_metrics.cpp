// test_metrics.cpp — pre-impact structure statistics and the propagation
// measures D, D per sector, u_w, eta, failures, scattered particles and
// chain speeds, on hand-made configurations with known answers.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "analysis_packings.hpp"
#include "rubble/analysis.hpp"
#include "rubble/error.hpp"

namespace {

using rubble::test::Packing;

rubble::StructureInput structure_input(const Packing& p, const rubble::Units& u) {
  return rubble::StructureInput{p.x, p.y, p.r, p.m, p.J, p.w, p.tq, p.contacts, u};
}

TEST(Quantile, LinearInterpolationSkippingNaN) {
  std::vector<double> scratch;
  const std::vector<double> v{3, 1, 2, std::nan(""), 4};
  EXPECT_DOUBLE_EQ(rubble::quantile(v, 0.5, scratch), 2.5);
  EXPECT_DOUBLE_EQ(rubble::quantile(v, 0.0, scratch), 1.0);
  EXPECT_DOUBLE_EQ(rubble::quantile(v, 1.0, scratch), 4.0);
  EXPECT_TRUE(std::isnan(rubble::quantile(std::vector<double>{}, 0.5, scratch)));
}

TEST(Quantile, TopFraction) {
  std::vector<double> v;
  for (int k = 1; k <= 10; ++k) v.push_back(k);
  std::vector<double> scratch;
  std::vector<std::uint8_t> flags(v.size());
  rubble::top_fraction(v, 0.3, flags, scratch);
  for (int k = 0; k < 10; ++k) EXPECT_EQ(flags[k], k >= 7 ? 1 : 0) << k;
  rubble::top_fraction(v, 0.5, flags, scratch);
  for (int k = 0; k < 10; ++k) EXPECT_EQ(flags[k], k >= 5 ? 1 : 0) << k;
  rubble::top_fraction(v, 1.0, flags, scratch);
  for (auto f : flags) EXPECT_EQ(f, 1);
  rubble::top_fraction(v, 0.0, flags, scratch);
  for (auto f : flags) EXPECT_EQ(f, 0);
}

TEST(TailFit, RecoversExponentialScale) {
  // Exact quantiles of x0 + Exp(scale) at the mid-points (k - 1/2)/m: the
  // maximum-likelihood scale is within 1% for m = 2000 (the mid-point rule
  // under-weights the far tail by ~ln(2m)/m), and the KS distance is of the
  // order 1/(2m) plus that bias.
  const double x0 = 5, scale = 2;
  const int m = 2000;
  std::vector<double> v{1.0, 2.0, 4.9};  // below x0: ignored
  for (int k = 1; k <= m; ++k) v.push_back(x0 - scale * std::log(1.0 - (k - 0.5) / m));
  const rubble::TailFit fit = rubble::fit_exponential_tail(v, x0);
  EXPECT_EQ(fit.samples, m);
  EXPECT_NEAR(fit.scale, scale, 0.01 * scale);
  EXPECT_LT(fit.ks, 0.01);
  // A uniform tail is far from exponential.
  std::vector<double> u;
  for (int k = 1; k <= m; ++k) u.push_back(x0 + 10.0 * (k - 0.5) / m);
  EXPECT_GT(rubble::fit_exponential_tail(u, x0).ks, 0.1);
}

TEST(Structure, SquarePackingFillingCoordinationGyration) {
  // L x M touching square packing: edge particles keep half their disk,
  // corners the segment beyond the chord between their two contacts
  // (pi r^2 / 4 - r^2 / 2); the boundary polygon has area
  // (L-1)(M-1) a^2 - a^2 / 2. Hence
  //   phi = (pi (L-1)(M-1) - 2) / (4 (L-1)(M-1) - 2).
  const int L = 6, M = 6;
  const double r = 1.0, a = 2 * r, F = 1.0;
  const Packing p = rubble::test::square_grid(L, M, a, r, F);
  rubble::Units u;  // sigma0 = 1
  const rubble::StructureReport s = rubble::analyze_structure(structure_input(p, u), {});
  const double cells = (L - 1) * (M - 1);
  EXPECT_NEAR(s.filling_fraction, (std::numbers::pi * cells - 2) / (4 * cells - 2), 1e-12);
  const double z = 2.0 * (2 * L * (M - 1)) / (L * M);
  EXPECT_DOUBLE_EQ(s.coordination_all, z);
  EXPECT_DOUBLE_EQ(s.coordination_no_rattlers, z);
  EXPECT_EQ(s.rattlers, 0);
  // Bulk: the (L-2)(M-2) particles off the outer boundary, 4 contacts each
  // (their contacts with boundary particles count).
  EXPECT_EQ(s.bulk_particles, (L - 2) * (M - 2));
  EXPECT_DOUBLE_EQ(s.coordination_bulk, 4.0);
  // Equal masses on a grid: R_g^2 = a^2 ((L^2 - 1) + (M^2 - 1)) / 12.
  EXPECT_NEAR(s.radius_of_gyration, a * std::sqrt((L * L - 1 + M * M - 1) / 12.0), 1e-12);
  EXPECT_NEAR(s.com_x, a * (L - 1) / 2, 1e-12);
  EXPECT_NEAR(s.com_y, a * (M - 1) / 2, 1e-12);
  // Interior: M = -F a I over A = a^2, Tr = -2F/a.
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (s.tessellation.coordination[k] == 4) {
      EXPECT_NEAR(s.trace[k], -2 * F / a, 1e-12) << k;
    }
  }
  EXPECT_EQ(s.stressed_particles, L * M);
  // The hull rule: the hull of the disks is the square of side (L - 1) a +
  // 2r (M likewise) with its four corners rounded off (r^2 (1 - pi / 4)
  // each). The sampled outlines miss < 1e-3 r^2 per corner arc.
  const double hull =
      ((L - 1) * a + 2 * r) * ((M - 1) * a + 2 * r) - 4 * r * r * (1 - std::numbers::pi / 4);
  EXPECT_NEAR(s.filling_fraction_hull, L * M * std::numbers::pi * r * r / hull, 2e-5);
}

TEST(Structure, StatisticsAreConsistent) {
  const Packing p = rubble::test::disordered(30, 26, 10.0, 21, 0.1, 5.0e5);
  rubble::Units u;
  u.sigma0 = 1.0e4;
  rubble::StructureOptions opt;
  opt.trace_threshold = 100;
  opt.histogram_bins = 25;
  const rubble::StructureReport s = rubble::analyze_structure(structure_input(p, u), opt);
  ASSERT_GT(s.stressed_particles, 100);
  // Recount from the per-particle traces.
  std::vector<double> abs;
  int chain = 0, above = 0;
  double mx = 0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (std::isnan(s.trace[k])) {
      EXPECT_FALSE(s.chain[k]);
      continue;
    }
    const double v = std::abs(s.trace[k]);
    abs.push_back(v);
    mx = std::max(mx, v);
    above += v > opt.trace_threshold ? 1 : 0;
    if (s.chain[k]) {
      ++chain;
      EXPECT_GT(v, s.median_abs_trace);
    } else {
      EXPECT_LE(v, s.median_abs_trace);
    }
  }
  EXPECT_EQ(static_cast<int>(abs.size()), s.stressed_particles);
  EXPECT_DOUBLE_EQ(s.max_abs_trace, mx);
  EXPECT_DOUBLE_EQ(s.median_over_max, s.median_abs_trace / mx);
  EXPECT_DOUBLE_EQ(s.p_trace_above, static_cast<double>(above) / static_cast<double>(abs.size()));
  EXPECT_NEAR(chain, s.stressed_particles / 2, 1);
  // The histogram is a probability density.
  double integral = 0;
  for (std::size_t b = 0; b < s.histogram_density.size(); ++b) {
    integral += s.histogram_density[b] * (s.histogram_edges[b + 1] - s.histogram_edges[b]);
  }
  EXPECT_NEAR(integral, 1.0, 1e-12);
  EXPECT_EQ(s.tail.samples, chain);
  EXPECT_GT(s.tail.scale, 0.0);
  // Compression everywhere: every defined trace is negative.
  for (double t : s.trace) {
    if (!std::isnan(t)) {
      EXPECT_LT(t, 0.0);
    }
  }
  EXPECT_GT(s.coordination_no_rattlers, s.coordination_all);
  EXPECT_GT(s.filling_fraction, 0.5);
  EXPECT_LT(s.filling_fraction, 1.0);
}

TEST(Structure, RattlersInAndOutsideTheBoundary) {
  const double r = 1.0, a = 2 * r;
  const Packing holed = rubble::test::hex_hexagon(3, a, r, true, 1.0);
  rubble::Units u;
  const rubble::StructureReport s0 = rubble::analyze_structure(structure_input(holed, u), {});
  // A loose particle far away: outside the boundary, changes only the
  // coordination with rattlers.
  Packing far = holed;
  far.add(100, 100, 0.5);
  const rubble::StructureReport s1 = rubble::analyze_structure(structure_input(far, u), {});
  EXPECT_EQ(s1.rattlers, 1);
  EXPECT_DOUBLE_EQ(s1.coordination_no_rattlers, s0.coordination_no_rattlers);
  EXPECT_LT(s1.coordination_all, s0.coordination_all);
  EXPECT_NEAR(s1.filling_fraction, s0.filling_fraction, 1e-15);
  // A small particle in the vacancy: inside, its whole disk counts.
  Packing in = holed;
  in.add(0.2, 0.1, 0.4);
  const rubble::StructureReport s2 = rubble::analyze_structure(structure_input(in, u), {});
  EXPECT_NEAR(s2.filling_fraction - s0.filling_fraction,
              std::numbers::pi * 0.16 / s0.tessellation.boundary_area, 1e-14);
  EXPECT_TRUE(std::isnan(s2.trace.back()));
}

// ------------------------------------------------------------- propagation

// Particles around the impacted particle 0 and the propagation setup over
// them (which points into the vectors): impact at t = 0.5 s, u_impact = 4,
// dt = 0.01 s, in units l0 = 1 m, t0 = 2 s, v0 = 0.5 m/s.
struct Impacted {
  std::vector<double> x, y, m, r, trace;
  std::vector<std::int32_t> coord;
  rubble::Units units;
  Impacted() {
    units.l0 = 1;
    units.t0 = 2;
    units.v0 = 0.5;
  }
  rubble::PropagationSetup setup() const {
    rubble::PropagationSetup s;
    s.x = x;
    s.y = y;
    s.mass = m;
    s.radius = r;
    s.pre_trace = trace;
    s.pre_coordination = coord;
    s.units = units;
    s.dt = 0.01;
    s.impact_time = 0.5;
    s.impact_particle = 0;
    s.impact_dir_x = 3;  // normalised inside
    s.impact_dir_y = 0;
    s.u_impact = 4;
    return s;
  }
};

// Nine particles on the axes around the impacted particle 0 at the origin:
// 1 (1,0), 2 (0,1), 3 (-1,0), 4 (0,-1), 5 (2,0), 6 (0,2), 7 (-2,0), 8 (0,-2).
// Equal masses: COM at the origin, R_g^2 = (4*1 + 4*4)/9 = 20/9.
struct Cross : Impacted {
  Cross() {
    x = {0, 1, 0, -1, 0, 2, 0, -2, 0};
    y = {0, 0, 1, 0, -1, 0, 2, 0, -2};
    m.assign(9, 1.0);
    r.assign(9, 0.5);
    // |Tr| = 100, 90, 80, 70, 60, 5, 4, 3, 2: median 60, S1 = {0, 1, 2, 3}.
    trace = {-100, -90, -80, -70, -60, -5, -4, -3, -2};
    coord = {1, 1, 1, 1, 1, 1, 1, 1, 0};
  }
};

// A frame at step `step` (time 0.01 step s, the setups' dt) with the
// particles at their pre-impact positions; it points into `p` and the
// velocity vectors.
rubble::PropagationFrame frame_at(const Impacted& p, std::int64_t step,
                                  const std::vector<double>& vx, const std::vector<double>& vy) {
  rubble::PropagationFrame f;
  f.step = step;
  f.time = 0.01 * static_cast<double>(step);
  f.x = p.x;
  f.y = p.y;
  f.vx = vx;
  f.vy = vy;
  return f;
}

// Velocities (m/s) for nondimensional speeds u along +y.
std::vector<double> speeds(const std::vector<double>& u, double v0) {
  std::vector<double> v;
  for (double s : u) v.push_back(s * v0);
  return v;
}

TEST(Propagation, DistanceSectorsWindowSpeedEta) {
  const Cross c;
  rubble::PropagationOptions opt;  // alpha = 0.01: u_th = 0.04
  opt.window_t0 = 0.25;            // T = 50 steps of 0.01 s (t0 = 2 s)
  rubble::PropagationAnalyzer an(c.setup(), opt);
  const double rg = std::sqrt(20.0 / 9.0);
  EXPECT_NEAR(an.radius_of_gyration(), rg, 1e-15);
  EXPECT_DOUBLE_EQ(an.u_threshold(), 0.04);
  const std::vector<double> zero(9, 0.0);

  // Frame A (step 100, tau = (1.0 - 0.5)/2): 0, 1, 2 move.
  const std::vector<double> vA = speeds({4, 1, 0.5, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01}, 0.5);
  // Shear max(|s12|, |s21|) = 50, 40, 1, 2, 3, 45, 4, 5, NaN: S2 = {0, 1, 5}.
  std::vector<double> stress(36, 0.0);
  const double s12[9] = {-50, 10, 1, -2, 0, 45, 4, 0, 0};
  const double s21[9] = {20, -40, 0.5, 1, 3, 0, -1, 5, 0};
  for (int k = 0; k < 9; ++k) {
    stress[4 * k + 1] = s12[k];
    stress[4 * k + 2] = s21[k];
  }
  stress[4 * 8 + 1] = std::nan("");
  // Contacts: (0,1) sliding, (1,5) rolling, (2,6) both, (3,7) intact.
  std::vector<rubble::Contact> contacts(4);
  const int pairs[4][2] = {{0, 1}, {1, 5}, {2, 6}, {3, 7}};
  const std::uint32_t flags[4] = {rubble::kSliding, rubble::kRolling,
                                  rubble::kSliding | rubble::kRolling, 0};
  for (int k = 0; k < 4; ++k) {
    auto& ct = contacts[k];
    ct.i = pairs[k][0];
    ct.j = pairs[k][1];
    const double dx = c.x[ct.j] - c.x[ct.i], dy = c.y[ct.j] - c.y[ct.i];
    const double d = std::hypot(dx, dy);
    ct.nx = dx / d;
    ct.ny = dy / d;
    ct.overlap = 1.0 - d;  // only (0,1) and (2,...) geometry matters below
    ct.flags = flags[k];
  }
  rubble::PropagationFrame fa = frame_at(c, 100, zero, vA);
  fa.contacts = contacts;
  fa.has_contacts = true;
  fa.stress = stress;
  const rubble::FrameMetrics A = an.add_frame(fa);
  EXPECT_DOUBLE_EQ(A.tau, 0.25);
  EXPECT_EQ(A.moving, 3);
  EXPECT_NEAR(A.D, 2.0 / (3 * rg), 1e-15);
  EXPECT_EQ(A.moving_sector[0], 2);  // the impacted particle and (1, 0)
  EXPECT_EQ(A.moving_sector[2], 1);  // (0, 1) at 90 degrees
  EXPECT_NEAR(A.D_sector[0], 1.0 / (2 * rg), 1e-15);
  EXPECT_NEAR(A.D_sector[2], 1.0 / rg, 1e-15);
  for (int s : {1, 3, 4, 5, 6, 7}) EXPECT_EQ(A.D_sector[s], 0.0) << s;
  EXPECT_TRUE(std::isnan(A.u_w));  // no frame one window earlier
  EXPECT_DOUBLE_EQ(A.eta, 2.0 / 3.0);
  EXPECT_EQ(A.sliding, 2);
  EXPECT_EQ(A.rolling, 2);
  ASSERT_EQ(A.failures.size(), 3u);
  EXPECT_EQ(A.failures_chain_pair, 2);  // (1,5) and (2,6); (0,1) are both in S1
  EXPECT_FALSE(A.failures[0].chain_pair);
  // Contact point of (0,1): x_0 + (r_0 - overlap/2) n = (0.5 + 0, 0) with overlap 0.
  EXPECT_DOUBLE_EQ(A.failures[0].x, 0.5);
  EXPECT_DOUBLE_EQ(A.failures[0].y, 0.0);
  EXPECT_EQ(A.zero_coordination, 2);  // particles 4 and 8
  ASSERT_EQ(A.scattered.size(), 1u);  // 8 had no contact before
  EXPECT_EQ(A.scattered[0], 4);
  // Chain speeds (S1 = 0..3) in unit bins: bin 0 holds 0 (u/u_impact = 1),
  // bin 1 holds 1, 2, 3 (0.25, 0.125, 0.0025).
  ASSERT_EQ(A.chain_speed_count.size(), 2u);
  EXPECT_EQ(A.chain_speed_count[0], 1);
  EXPECT_EQ(A.chain_speed_count[1], 3);
  EXPECT_DOUBLE_EQ(A.chain_speed_mean[0], 1.0);
  EXPECT_NEAR(A.chain_speed_mean[1], (0.25 + 0.125 + 0.0025) / 3, 1e-15);
  EXPECT_DOUBLE_EQ(A.chain_speed_max[1], 0.25);
  // Movers on chains against chance at the same distance (unit bins from
  // the impact point): bin 1 holds 1, 2, 3, 4 of which 1, 2, 3 are S1 (3/4),
  // bin 2 holds 5..8, none in S1. Movers 1, 2 (the impacted 0 left out): two
  // on chains where chance expects 3/4 + 3/4.
  EXPECT_EQ(A.moving_response, 2);
  EXPECT_EQ(A.moving_chain, 2);
  EXPECT_DOUBLE_EQ(A.moving_chain_chance, 1.5);

  // Frame B (step 150): 5 and 7 join; the impacted particle has moved to
  // (0.5, 0), distances stay measured from its pre-impact position.
  std::vector<double> xb = c.x;
  xb[0] = 0.5;
  const std::vector<double> vB = speeds({4, 1, 0.5, 0.01, 0.01, 0.2, 0.01, 0.3, 0.01}, 0.5);
  rubble::PropagationFrame fb;
  fb.step = 150;
  fb.time = 1.5;
  fb.x = xb;
  fb.y = c.y;
  fb.vx = vB;  // along x this time: only the magnitude matters
  fb.vy = zero;
  const rubble::FrameMetrics B = an.add_frame(fb);
  const double DB = (0.5 + 1 + 1 + 2 + 2) / (5 * rg);
  EXPECT_NEAR(B.D, DB, 1e-15);
  EXPECT_EQ(B.moving_sector[4], 1);  // (-2, 0) at 180 degrees
  EXPECT_NEAR(B.D_sector[4], 2 / rg, 1e-15);
  // T = 0.25 t0 = 50 steps of 0.01 s.
  EXPECT_NEAR(B.u_w, (DB - A.D) / 0.25, 1e-13);
  EXPECT_TRUE(std::isnan(B.eta));  // no stress in this frame
  EXPECT_EQ(B.sliding, -1);        // no contacts in this frame
  // 5 and 7 join, off the chains where chance says 0: still 2 of 4 movers
  // on chains, chance 1.5 of 4. The bins are the pre-impact distances.
  EXPECT_EQ(B.moving_response, 4);
  EXPECT_EQ(B.moving_chain, 2);
  EXPECT_DOUBLE_EQ(B.moving_chain_chance, 1.5);

  // Frame C (step 180): one window back is step 130, 60% of the way from A to B.
  const std::vector<double> vC = speeds({4, 1, 0.5, 0.05, 0.01, 0.2, 0.01, 0.3, 0.01}, 0.5);
  const rubble::PropagationFrame fc = frame_at(c, 180, vC, zero);
  const rubble::FrameMetrics C = an.add_frame(fc);
  const double DC = 7.0 / (6 * rg);
  EXPECT_NEAR(C.D, DC, 1e-15);
  EXPECT_NEAR(C.u_w, (DC - (A.D + 0.6 * (DB - A.D))) / 0.25, 1e-13);
  EXPECT_EQ(an.frames().size(), 3u);

  // Steps must increase.
  EXPECT_THROW(an.add_frame(fc), rubble::Error);
}

// Responders and the response delay: the impacted particle 0 at the
// origin; six particles in distance bin 1 (at 1.5) and six in bin 2 (at 2.5),
// three chain and three non-chain in each; one non-chain particle far out
// (bin 10, alone). |Tr| ranks 0 and the six chain particles in S1 (7 of 14).
TEST(Propagation, RespondersAndResponseDelayPerDistanceBin) {
  Impacted p;
  p.x = {0};
  p.y = {0};
  p.trace = {-100};
  for (double d : {1.5, 2.5}) {
    for (int k = 0; k < 6; ++k) {
      const double a = 2 * std::numbers::pi * (k + 0.5) / 6;
      p.x.push_back(d * std::cos(a));
      p.y.push_back(d * std::sin(a));
      p.trace.push_back(k < 3 ? -50.0 - k : -5.0 - k);  // 1..3 and 7..9 chain
    }
  }
  p.x.push_back(10.5);
  p.y.push_back(0);
  p.trace.push_back(-1);
  const std::size_t n = p.x.size();
  p.m.assign(n, 1.0);
  p.r.assign(n, 0.25);
  p.coord.assign(n, 1);
  const rubble::PropagationSetup s = p.setup();
  rubble::PropagationAnalyzer an(s, rubble::PropagationOptions{});
  const std::vector<double> zero(n, 0.0);
  auto frame = [&](std::int64_t step, const std::vector<int>& moving) {
    std::vector<double> u(n, 0.0);
    u[0] = 4;
    for (int k : moving) u[static_cast<std::size_t>(k)] = 1.0;
    const std::vector<double> vy = speeds(u, s.units.v0);
    return an.add_frame(frame_at(p, step, zero, vy));
  };
  // tau 0.25: bin 1's chain particles and one of its non-chain particles.
  const rubble::FrameMetrics A = frame(100, {1, 2, 3, 4});
  EXPECT_EQ(A.responded_response, 4);
  EXPECT_EQ(A.responded_chain, 3);
  EXPECT_DOUBLE_EQ(A.responded_chain_chance, 2.0);  // 4 in a bin half chain
  // Reach: the reached particles' distances (all 1.5) over the extent 10.5.
  EXPECT_DOUBLE_EQ(A.reach, 1.5 / 10.5);
  // tau 0.5: those four at rest; bin 1's other non-chain particles and bin
  // 2's chain particles move. Responders keep the four at rest.
  const rubble::FrameMetrics B = frame(150, {5, 6, 7, 8, 9});
  EXPECT_EQ(B.moving_response, 5);
  EXPECT_EQ(B.moving_chain, 3);
  EXPECT_EQ(B.responded_response, 9);
  EXPECT_EQ(B.responded_chain, 6);
  EXPECT_DOUBLE_EQ(B.responded_chain_chance, 4.5);
  // Six at 1.5 and three at 2.5: the 95th percentile (position 7.6 of 0..8) is 2.5.
  EXPECT_DOUBLE_EQ(B.reach, 2.5 / 10.5);
  // tau 0.75: two of bin 2's non-chain particles; its third never moves.
  frame(200, {10, 11});
  const std::vector<double>& tau = an.response_tau();
  EXPECT_TRUE(std::isnan(tau[0]));
  EXPECT_DOUBLE_EQ(tau[1], 0.25);
  EXPECT_DOUBLE_EQ(tau[5], 0.5);
  EXPECT_DOUBLE_EQ(tau[10], 0.75);
  EXPECT_TRUE(std::isinf(tau[12]));
  // Bin 1: chain median 0.25, non-chain {0.25, 0.5, 0.5} median 0.5;
  // bin 2: chain 0.5, non-chain {0.75, 0.75, inf} median 0.75. Both weigh 6;
  // the far bin has one particle and stays out.
  const auto d = an.response_delay();
  EXPECT_EQ(d.bins, 2);
  EXPECT_EQ(d.bins_chain_first, 2);
  EXPECT_DOUBLE_EQ(d.delay, 0.25);
  // D's ceiling: the mean pre-impact distance from the impact point
  // (0, six at 1.5, six at 2.5, one at 10.5) over R_g.
  EXPECT_NEAR(an.distance_ceiling(), (6 * 1.5 + 6 * 2.5 + 10.5) / 14 / an.radius_of_gyration(),
              1e-14);
}

// eta's two readings of S1: ranked over the particles with a stress (eta)
// or over all N, those without a stress at the bottom (eta_all_n).
TEST(Propagation, EtaWithS1RankedOverTheNetworkOrOverAllParticles) {
  Cross c;
  // 5, 6, 7 without contacts (no stress). Over the six with a stress
  // (100, 90, 80, 70, 60, 2: median 75) S1 = {0, 1, 2}; over all nine
  // (0, 0, 0 at the bottom: median 60) S1 = {0, 1, 2, 3}.
  c.trace = {-100, -90, -80, -70, -60, NAN, NAN, NAN, -2};
  rubble::PropagationAnalyzer an(c.setup(), rubble::PropagationOptions{});
  // Shear 50, 1, 1, 48, 1, 45, 1, 1, NaN: S2 = the top 30% = {0, 3, 5}.
  std::vector<double> stress(36, 0.0);
  const double s12[9] = {50, 1, 1, 48, 1, 45, 1, 1, NAN};
  for (int k = 0; k < 9; ++k) stress[4 * k + 1] = s12[k];
  const std::vector<double> zero(9, 0.0);
  rubble::PropagationFrame f = frame_at(c, 100, zero, zero);
  f.stress = stress;
  const rubble::FrameMetrics m = an.add_frame(f);
  EXPECT_EQ(m.eta_count, 3);
  EXPECT_DOUBLE_EQ(m.eta, 1.0 / 3.0);        // {0}
  EXPECT_DOUBLE_EQ(m.eta_all_n, 2.0 / 3.0);  // {0, 3}
  EXPECT_EQ(m.eta_reached_count, 0);         // nothing has moved
  // Next frame: particle 1 takes 0's shear (S2 = {1, 3, 5}) and 1 and 3
  // move above u_th (u = 1 > 0.04), as does the impacted 0, which never
  // counts as reached. Of S2 the reached are {1, 3}, of those in S1 {1}.
  const double s12_next[9] = {1, 50, 1, 48, 1, 45, 1, 1, NAN};
  for (int k = 0; k < 9; ++k) stress[4 * k + 1] = s12_next[k];
  const std::vector<double> vy = speeds({1, 1, 0, 1, 0, 0, 0, 0, 0}, c.units.v0);
  rubble::PropagationFrame g = frame_at(c, 110, zero, vy);
  g.stress = stress;
  const rubble::FrameMetrics n = an.add_frame(g);
  EXPECT_EQ(n.eta_count, 3);
  EXPECT_EQ(n.eta_reached_count, 2);
  EXPECT_EQ(n.eta_reached_s1, 1);
}

TEST(Propagation, SectorsAnticlockwiseFromImpactDirection) {
  Cross c;
  rubble::PropagationSetup s = c.setup();
  // Impact along -y: angles are measured from -y, anticlockwise.
  s.impact_dir_x = 0;
  s.impact_dir_y = -2.5;
  rubble::PropagationAnalyzer an(s, {});
  const double base = -std::numbers::pi / 2;
  // Every 5 degrees, offset by 2.5 to stay off the sector boundaries.
  for (int k = 0; k < 72; ++k) {
    const double deg = 2.5 + 5.0 * k;
    const double th = base + deg * std::numbers::pi / 180;
    EXPECT_EQ(an.sector_of(std::cos(th), std::sin(th)), static_cast<int>(deg / 45)) << deg;
  }
  // Exact boundaries belong to the sector they open.
  s.impact_dir_x = 1;
  s.impact_dir_y = 0;
  rubble::PropagationAnalyzer ax(s, {});
  EXPECT_EQ(ax.sector_of(1, 0), 0);
  EXPECT_EQ(ax.sector_of(1, 1), 1);
  EXPECT_EQ(ax.sector_of(0, 1), 2);
  EXPECT_EQ(ax.sector_of(-1, 1), 3);
  EXPECT_EQ(ax.sector_of(-1, 0), 4);
  EXPECT_EQ(ax.sector_of(-1, -1), 5);
  EXPECT_EQ(ax.sector_of(0, -1), 6);
  EXPECT_EQ(ax.sector_of(1, -1), 7);
  EXPECT_EQ(ax.sector_of(0, 0), 0);
}

TEST(Propagation, AbsoluteThresholdAndErrors) {
  Cross c;
  rubble::PropagationOptions opt;
  opt.u_threshold = 0.5;
  rubble::PropagationAnalyzer an(c.setup(), opt);
  EXPECT_DOUBLE_EQ(an.u_threshold(), 0.5);
  rubble::PropagationSetup bad = c.setup();
  bad.impact_particle = 9;
  EXPECT_THROW(rubble::PropagationAnalyzer(bad, {}), rubble::Error);
  bad = c.setup();
  bad.impact_dir_x = bad.impact_dir_y = 0;
  EXPECT_THROW(rubble::PropagationAnalyzer(bad, {}), rubble::Error);
  bad = c.setup();
  bad.u_impact = 0;
  EXPECT_THROW(rubble::PropagationAnalyzer(bad, {}), rubble::Error);
  // Nobody faster than the threshold: D = 0 in every sector.
  const std::vector<double> zero(9, 0.0);
  rubble::PropagationFrame f;
  f.step = 1;
  f.x = c.x;
  f.y = c.y;
  f.vx = zero;
  f.vy = zero;
  const rubble::FrameMetrics m = an.add_frame(f);
  EXPECT_EQ(m.moving, 0);
  EXPECT_EQ(m.D, 0.0);
}

}  // namespace

// A contact resting at its cap before the impact is not a failure of the
// response; a bit it gains later, or a new contact at its cap, is.
TEST(PreImpactFlags, KeepsOnlyBitsNewSinceTheImpact) {
  using rubble::Contact;
  std::vector<Contact> pre(3);
  pre[0].i = 0, pre[0].j = 1, pre[0].flags = rubble::kRolling;
  pre[1].i = 0, pre[1].j = 2, pre[1].flags = 0;
  pre[2].i = 3, pre[2].j = 4, pre[2].flags = rubble::kSliding | rubble::kRolling;
  const rubble::PreImpactFlags f(pre);
  Contact c;
  c.i = 0, c.j = 1, c.flags = rubble::kRolling;
  EXPECT_EQ(f.new_flags(c), 0u);  // still resting at the rolling cap
  c.flags = rubble::kRolling | rubble::kSliding;
  EXPECT_EQ(f.new_flags(c), static_cast<std::uint32_t>(rubble::kSliding));  // now slides too
  c.i = 0, c.j = 2, c.flags = rubble::kSliding;
  EXPECT_EQ(f.new_flags(c), static_cast<std::uint32_t>(rubble::kSliding));  // was below its cap
  c.i = 5, c.j = 6, c.flags = rubble::kRolling;
  EXPECT_EQ(f.new_flags(c), static_cast<std::uint32_t>(rubble::kRolling));  // a new contact
  c.i = 3, c.j = 4, c.flags = rubble::kSliding | rubble::kRolling;
  EXPECT_EQ(f.new_flags(c), 0u);
  EXPECT_EQ(rubble::PreImpactFlags().new_flags(c), c.flags);  // no pre-impact state
}
