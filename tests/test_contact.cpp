// test_contact.cpp — the contact model and integrator against analytic
// results: Hertz collision time and overlap, restitution over the speed
// range, oblique impacts (Coulomb bound), the rolling cap, Nesterenko's
// solitary wave in a chain.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "broadphase.hpp"
#include "contact_kernel.hpp"
#include "rubble/binary_collision.hpp"
#include "rubble/error.hpp"
#include "rubble/world.hpp"
#include "test_gas.hpp"

namespace rubble {
namespace {

using test::free_def;

// Head-on collision of spheres of radii r1, r2 at relative speed v, with dt
// a fraction of the analytic Hertz time: the library's own experiment
// (rubble collide), so the test checks exactly what users run.
BinaryCollisionResult head_on(double r1, double r2, double v, double restitution,
                              double steps_per_contact) {
  Material mat;
  mat.restitution_n = mat.restitution_s = restitution;
  return simulate_binary_collision(mat, 2 * r1, 2 * r2, v, steps_per_contact);
}

TEST(Contact, ElasticHeadOnMatchesHertz) {
  Material mat;
  for (double v : {5e-3, 5e-2, 0.5, 5.0}) {
    for (auto [r1, r2] : {std::pair{5.0, 5.0}, std::pair{2.5, 5.0}}) {
      // 1000 steps per contact: counting contact steps resolves the duration
      // to 0.1%, well inside the 1% tolerance.
      const BinaryCollisionResult res = head_on(r1, r2, v, 1.0, 1000);
      const double tc = hertz_contact_time(mat, r1, r2, v);
      const double dmax = hertz_max_overlap(mat, r1, r2, v);
      EXPECT_NEAR(res.duration_s / tc, 1.0, 0.01) << "v=" << v << " r1=" << r1;
      EXPECT_NEAR(res.max_overlap_m / dmax, 1.0, 0.01) << "v=" << v << " r1=" << r1;
      EXPECT_NEAR(res.energy_ratio, 1.0, 1e-6) << "v=" << v << " r1=" << r1;
      EXPECT_NEAR(res.restitution, 1.0, 1e-3);
    }
  }
}

TEST(Contact, RestitutionIsCalibratedOverTheSpeedRange) {
  // The damping constant is calibrated on the scale-free clipped Hertz
  // equation, so the only error left is time discretisation: 50 steps per
  // contact keeps it well inside the +-3% the paper's range requires.
  for (double v : {5e-3, 5e-2, 0.5, 5.0}) {
    for (auto [r1, r2] : {std::pair{5.0, 5.0}, std::pair{2.5, 5.0}}) {
      const BinaryCollisionResult res = head_on(r1, r2, v, 0.4, 50);
      EXPECT_NEAR(res.restitution, 0.4, 0.4 * 0.03) << "v=" << v << " r1=" << r1;
    }
  }
}

TEST(Contact, DampingConstantReproducesRestitutionExactly) {
  // Finely resolved collisions hit the target to 0.2% for any restitution.
  for (double e : {0.1, 0.4, 0.8}) {
    const BinaryCollisionResult res = head_on(5.0, 5.0, 0.05, e, 2000);
    EXPECT_NEAR(res.restitution, e, 2e-3 * e) << "e=" << e;
  }
}

// Oblique impact of a sphere (r = 5 m) on a "wall": a sphere so large and
// heavy (r = 1e5 m) that the effective mass and radius are the small
// sphere's and the normal does not turn while they slide past each other —
// Chung & Ooi (2011) test 6 geometry. vn: normal speed, vt: tangential speed.
struct ObliqueResult {
  double spin = 0;  // final angular velocity of the sphere (rad/s)
  double dvt = 0;   // change of its tangential velocity (m/s)
  double dvn = 0;   // change of its normal velocity (m/s)
  long sliding = 0, steps = 0;
};

ObliqueResult oblique(double vn, double vt, bool friction = true) {
  const double r = 5.0, R = 1e5;
  Material mat;
  const double tc = hertz_contact_time(mat, r, R, vn);
  WorldDef def = free_def(2, tc / 200);
  def.effects.friction = friction;
  def.effects.rolling = false;
  World w(def);
  const double gap = 0.25 * vn * w.dt();
  w.add_particle({.x = -r - gap, .y = 0, .radius = r, .vx = vn, .vy = vt});
  w.add_particle({.x = R, .y = 0, .radius = R});
  bool touched = false;
  ObliqueResult res;
  for (int k = 0; k < 100000; ++k) {
    w.step();
    if (!w.contacts().empty()) {
      touched = true;
      ++res.steps;
    } else if (touched) {
      break;
    }
  }
  res.spin = w.state().omega[0];
  res.dvt = w.state().vy[0] - vt;
  res.dvn = w.state().vx[0] - vn;
  res.sliding = w.counters().sliding_events;
  return res;
}

TEST(Contact, ObliqueGrossSlidingMatchesCoulombImpulse) {
  // Far into the sliding regime (vt/vn = 10 >> 7/2 mu (1+e)) the tangential
  // impulse is mu times the normal one throughout: the tangential velocity
  // changes by mu (1+e) vn and the spin becomes 5/2 mu (1+e) vn / r.
  const double vn = 0.05, vt = 0.5, mu = 1.0, e = 0.4, r = 5.0;
  const ObliqueResult res = oblique(vn, vt);
  // 1%: at 200 steps per contact the restitution is within ~0.2%; the
  // lever arm r - delta/2 differs from r by < 1e-4.
  EXPECT_NEAR(res.dvn / (-(1 + e) * vn), 1.0, 0.01);
  EXPECT_NEAR(res.dvt / (-mu * (1 + e) * vn), 1.0, 0.01);
  EXPECT_NEAR(res.spin / (-2.5 * mu * (1 + e) * vn / r), 1.0, 0.01);
  EXPECT_GT(res.sliding, res.steps * 9 / 10) << "gross sliding: capped nearly every step";
}

TEST(Contact, ObliqueStickingStaysBelowTheCoulombBound) {
  // At a small tangential speed the contact sticks for most of the impact:
  // the tangential impulse is below mu J_n and the tangential surface
  // velocity cannot grow (|final| <= |initial|; it reverses partially).
  const double vn = 0.05, vt = 0.005, r = 5.0;
  const ObliqueResult res = oblique(vn, vt);
  const double bound = 1.0 * (1 + 0.4) * vn;
  EXPECT_LT(std::fabs(res.dvt), bound);
  EXPECT_LT(res.sliding, res.steps / 2);
  // Surface velocity of the sphere at the contact point along y.
  const double final_surface = (vt + res.dvt) + res.spin * r;
  EXPECT_LE(std::fabs(final_surface), vt);
  // The 2/7 rule: a sphere that ends rolling has lost 2/7 of vt; elastic
  // tangential recovery makes the loss larger, never smaller than zero.
  EXPECT_LT(res.dvt, 0);
  // Without friction nothing tangential happens (up to the wall's 1e-8 rad: dvt ~ (1+e) vn 1e-8
  // turn of the normal).
  const ObliqueResult frictionless = oblique(vn, vt, false);
  EXPECT_EQ(frictionless.spin, 0.0);
  EXPECT_NEAR(frictionless.dvt, 0.0, 1e-6 * vt);
}

TEST(Contact, RollingTorqueSaturatesAtItsCapAndIsFlagged) {
  // Two spheres held in contact by a uniform "gravity" pushing one onto the
  // other is not available without walls; instead drive the kernel directly:
  // a static overlap and a growing rolling spring.
  ContactParams cp;
  Material mat;
  cp.e_star = effective_youngs(mat);
  cp.g_star = effective_shear(mat);
  cp.friction = mat.friction;
  cp.beta = mat.shape_beta;
  cp.damp_n = 0;
  cp.damp_s = 0;
  const double r = 5.0, delta = 1e-3;
  const double x[2] = {0, 2 * r - delta}, y[2] = {0, 0}, v[2] = {0, 0};
  const double m = sphere_mass(mat, r);
  const double mass[2] = {m, m}, radius[2] = {r, r};
  const KernelParticles kp{x, y, v, v, v, radius, mass};
  const Broadphase::Pair pair{0, 1};
  const double r_eff = r / 2;
  const double k_n = 4.0 / 3.0 * std::sqrt(r_eff * delta) * cp.e_star;
  const double fn = k_n * delta;
  const double cap = 0.525 * fn * cp.beta * r_eff;
  const double k_r = 0.25 * std::pow(cp.beta * r_eff, 2) * k_n;
  auto kernel = select_contact_kernel(true, true, true);
  for (double delta_r : {0.5 * cap / k_r, 0.99 * cap / k_r, 1.01 * cap / k_r, 3 * cap / k_r}) {
    Contact prev;
    prev.i = 0;
    prev.j = 1;
    prev.delta_r = delta_r;
    Contact out;
    std::size_t count = 0;
    OverlapReport worst;
    kernel(cp, kp, {&pair, 1}, {&prev, 1}, 0.0, &out, &count, &worst);
    ASSERT_EQ(count, 1u);
    const bool capped = delta_r * k_r > cap;
    EXPECT_EQ((out.flags & kRolling) != 0, capped) << delta_r * k_r / cap;
    EXPECT_NEAR(out.fn, fn, 1e-9 * fn);
    // 1e-12: k_n, k_r and the cap are recomputed in the kernel with a
    // different operation order than here.
    if (capped) {
      EXPECT_NEAR(std::fabs(out.mr), cap, 1e-12 * cap);
      EXPECT_NEAR(std::fabs(out.delta_r) * k_r, cap, 1e-12 * cap) << "spring carries the cap";
    } else {
      EXPECT_NEAR(out.mr, -k_r * delta_r, 1e-12 * cap);
    }
  }
}

// A straight chain of equal spheres just touching, struck at one end.
struct ChainWave {
  double speed = 0;   // measured pulse speed (m/s)
  double v_peak = 0;  // peak particle velocity in the travelling pulse (m/s)
  double width = 0;   // pulse width (particles above 1% of the peak)
};

ChainWave chain_wave(double striker, double precompression) {
  const int n = 120;
  const double r = 5.0, d = 2 * r;
  Material mat;
  const double tc = hertz_contact_time(mat, r, r, striker);
  WorldDef def = free_def(n, tc / 200, 1.0);
  def.effects.friction = false;
  def.effects.rolling = false;
  World w(def);
  for (int k = 0; k < n; ++k) {
    w.add_particle({.x = k * (d - precompression), .y = 0, .radius = r});
  }
  if (precompression > 0) {
    // Hold a pre-compressed chain: the last particle is made effectively
    // immovable (test-only access to the state), the first is the striker.
    WorldState s = w.snapshot();
    s.inv_mass[static_cast<std::size_t>(n - 1)] = 0;
    w.restore(s);
  }
  w.set_velocity(0, striker, 0);
  // Time at which particle k reaches its peak velocity.
  std::vector<double> peak_v(n, 0), peak_t(n, 0);
  std::vector<double> snapshot;
  double snap_time = -1;
  for (int s = 0; s < 400000; ++s) {
    w.step();
    const auto st = w.state();
    for (int k = 0; k < n; ++k) {
      if (st.vx[k] > peak_v[k]) {
        peak_v[k] = st.vx[k];
        peak_t[k] = w.time();
      }
    }
    if (snap_time < 0 && st.vx[70] > 0.5 * peak_v[50] && peak_v[50] > 0) {
      snapshot.assign(st.vx.begin(), st.vx.end());
      snap_time = w.time();
    }
    if (peak_v[100] > 0 && st.vx[100] < 0.5 * peak_v[100]) break;
  }
  ChainWave cw;
  // Steady state is reached after ~10 particles; fit between 40 and 90.
  cw.speed = 50 * (d - precompression) / (peak_t[90] - peak_t[40]);
  cw.v_peak = 0;
  for (int k = 40; k <= 90; ++k) cw.v_peak += peak_v[k] / 51;
  int wide = 0;
  for (double v : snapshot) wide += v > 0.01 * cw.v_peak ? 1 : 0;
  cw.width = wide;
  return cw;
}

TEST(Contact, NesterenkoSolitaryWaveSpeed) {
  Material mat;
  const double c =
      std::sqrt(2 * mat.youngs_modulus /
                (std::numbers::pi * mat.density * (1 - std::pow(mat.poisson_ratio, 2))));
  for (double striker : {0.01, 0.1, 1.0}) {
    const ChainWave cw = chain_wave(striker, 0.0);
    const double vs = std::pow(16.0 / 25.0, 0.2) * std::pow(c, 0.8) * std::pow(cw.v_peak, 0.2);
    // 3%: the long-wave formula is exact for the continuum soliton; the
    // discrete chain's wave is within ~1% of it (Nesterenko 2001, ch. 1).
    EXPECT_NEAR(cw.speed / vs, 1.0, 0.03) << "striker " << striker;
    // Compacton width 5 pi D / sqrt(10) ~ 5 diameters; particles above 1% of
    // the peak lie in that support.
    EXPECT_GE(cw.width, 3);
    EXPECT_LE(cw.width, 7);
    // Peak particle speed in the steady pulse is ~0.68 of the striker's.
    EXPECT_GT(cw.v_peak, 0.5 * striker);
    EXPECT_LT(cw.v_peak, 0.9 * striker);
  }
}

TEST(Contact, PrecompressedChainIsFaster) {
  // Sound speed grows with the static overlap (c0 ~ delta0^(1/4)): a weak
  // pulse in a pre-compressed chain travels faster than in a loose one.
  const double d = 10.0;
  const ChainWave loose = chain_wave(1e-3, 0.0);
  const ChainWave tight_a = chain_wave(1e-3, 1e-7 * d);
  const ChainWave tight_b = chain_wave(1e-3, 1e-5 * d);
  EXPECT_GT(tight_a.speed, loose.speed);
  EXPECT_GT(tight_b.speed, tight_a.speed);
}

}  // namespace
}  // namespace rubble
