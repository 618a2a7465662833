// test_gravity_direct.cpp — direct summation and the potential energy
// (engine/src/gravity/gravity_direct.cpp): the pair law, conservation laws,
// determinism, and two dynamical validations (a Kepler orbit and the
// free-fall collapse of a cold disk).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "gravity/test_aggregate.hpp"
#include "rubble/gravity.hpp"

namespace {

constexpr double kG = 6.674e-11;
constexpr double kPi = std::numbers::pi;

struct System {
  std::vector<double> x, y, m, r;
  rubble::GravityInput input() const { return {x, y, m, r, kG}; }
  std::size_t size() const { return x.size(); }
};

double sphere_mass(double radius) {
  return 3400 * 4.0 / 3.0 * kPi * radius * radius * radius;
}

const rubble::TestAggregate& aggregate3000() {
  static const rubble::TestAggregate a = rubble::make_test_aggregate({});
  return a;
}

TEST(GravityDirect, TouchingSpheresFeelTheNewtonianForce) {
  // Two spheres in contact (r = s): exactly G m1 m2 / s^2 on each.
  const double r1 = 5, r2 = 2.5, s = r1 + r2;
  System sys{{0, s}, {0, 0}, {sphere_mass(r1), sphere_mass(r2)}, {r1, r2}};
  std::vector<double> ax(2), ay(2);
  rubble::gravity_direct(sys.input(), ax, ay, 1);
  // Tolerance: a handful of roundings in r^3 and one division.
  EXPECT_NEAR(ax[0], kG * sys.m[1] / (s * s), 1e-14 * kG * sys.m[1] / (s * s));
  EXPECT_NEAR(ax[1], -kG * sys.m[0] / (s * s), 1e-14 * kG * sys.m[0] / (s * s));
  EXPECT_EQ(ay[0], 0.0);
  EXPECT_EQ(ay[1], 0.0);
}

TEST(GravityDirect, OverlapLawIsLinearAndContinuous) {
  const double r1 = 5, r2 = 5, s = r1 + r2;
  auto force_at = [&](double d) {
    System sys{{0, d}, {0, 0}, {1e9, 2e9}, {r1, r2}};
    std::vector<double> ax(2), ay(2);
    rubble::gravity_direct(sys.input(), ax, ay, 1);
    return ax[0];
  };
  const double contact = kG * 2e9 / (s * s);
  // Just inside and just outside contact: continuous to 1e-9 relative
  // (the law itself changes by 2 * 1e-9 over the step).
  EXPECT_NEAR(force_at(s * (1 - 1e-9)), contact, 3e-9 * contact);
  EXPECT_NEAR(force_at(s * (1 + 1e-9)), contact, 3e-9 * contact);
  // Inside: G m r / s^3, half the contact force at half the distance.
  EXPECT_NEAR(force_at(0.5 * s), 0.5 * contact, 1e-14 * contact);
}

TEST(GravityDirect, CoincidentCentresAreFiniteAndZero) {
  System sys{{3, 3, 3, 50}, {1, 1, 1, 1}, {1e9, 2e9, 3e9, 1e9}, {2.5, 5, 5, 2.5}};
  std::vector<double> ax(4), ay(4);
  rubble::gravity_direct(sys.input(), ax, ay, 1);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_TRUE(std::isfinite(ax[i]) && std::isfinite(ay[i])) << i;
  }
  // The coincident particles only feel particle 3.
  const double far = kG * 1e9 / (47.0 * 47.0);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_NEAR(ax[i], far, 1e-14 * far);
  const double u = rubble::gravity_potential_energy(sys.input(), 1);
  EXPECT_TRUE(std::isfinite(u));
}

TEST(GravityDirect, ConservesMomentum) {
  // Each pair force is computed twice (once per row) from the same exactly
  // antisymmetric separation, so the total force is zero up to rounding of
  // the products and the row sums: ~1e-16 * sqrt(N) relative.
  const auto& a = aggregate3000();
  const std::size_t n = a.x.size();
  std::vector<double> ax(n), ay(n);
  rubble::gravity_direct({a.x, a.y, a.mass, a.radius, kG}, ax, ay, 2);
  double fx = 0, fy = 0, fabs_sum = 0;
  for (std::size_t i = 0; i < n; ++i) {
    fx += a.mass[i] * ax[i];
    fy += a.mass[i] * ay[i];
    fabs_sum += a.mass[i] * std::hypot(ax[i], ay[i]);
  }
  EXPECT_LT(std::hypot(fx, fy) / fabs_sum, 1e-12);
}

TEST(GravityDirect, BitwiseIdenticalForOneAndTwoThreads) {
  const auto& a = aggregate3000();
  const std::size_t n = a.x.size();
  std::vector<double> ax1(n), ay1(n), ax2(n), ay2(n);
  const rubble::GravityInput in{a.x, a.y, a.mass, a.radius, kG};
  rubble::gravity_direct(in, ax1, ay1, 1);
  rubble::gravity_direct(in, ax2, ay2, 2);
  EXPECT_EQ(std::memcmp(ax1.data(), ax2.data(), n * sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(ay1.data(), ay2.data(), n * sizeof(double)), 0);
  EXPECT_EQ(rubble::gravity_potential_energy(in, 1), rubble::gravity_potential_energy(in, 2));
}

TEST(GravityDirect, MatchesAPlainDoubleLoop) {
  // The lane-split sums differ from a sequential loop only in rounding:
  // relative difference ~ eps * sum|a_ij| / |a_i|, far below 1e-10 here.
  const auto& a = aggregate3000();
  const std::size_t n = 500;
  std::vector<double> ax(n), ay(n);
  const rubble::GravityInput in{std::span(a.x).first(n), std::span(a.y).first(n),
                                std::span(a.mass).first(n), std::span(a.radius).first(n), kG};
  rubble::gravity_direct(in, ax, ay, 1);
  for (std::size_t i = 0; i < n; ++i) {
    double sx = 0, sy = 0;
    for (std::size_t j = 0; j < n; ++j) {
      if (j == i) continue;
      const double dx = a.x[j] - a.x[i], dy = a.y[j] - a.y[i];
      const double d = std::sqrt(dx * dx + dy * dy), s = a.radius[i] + a.radius[j];
      const double f = kG * a.mass[j] / (d >= s ? d * d * d : s * s * s);
      sx += f * dx;
      sy += f * dy;
    }
    EXPECT_NEAR(ax[i], sx, 1e-10 * std::hypot(sx, sy)) << i;
    EXPECT_NEAR(ay[i], sy, 1e-10 * std::hypot(sx, sy)) << i;
  }
}

TEST(GravityDirect, PotentialEnergyIsConsistentWithTheForces) {
  // Central differences of U against -m_i a_i for a small cluster that
  // includes overlapping pairs (particles 0-1 overlap by 1% of s).
  // Truncation error ~ h^2 U''' and rounding ~ eps |U| / h: both below 1e-7
  // of the force for h = 1e-4 m at spacings of ~10 m.
  System sys;
  std::mt19937_64 rng(7);
  auto u01 = [&] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  for (int i = 0; i < 40; ++i) {
    const double r = i % 2 == 0 ? 5.0 : 2.5;
    sys.x.push_back(100 * u01());
    sys.y.push_back(100 * u01());
    sys.r.push_back(r);
    sys.m.push_back(sphere_mass(r));
  }
  sys.x[1] = sys.x[0] + 0.99 * (sys.r[0] + sys.r[1]);
  sys.y[1] = sys.y[0];
  const std::size_t n = sys.size();
  std::vector<double> ax(n), ay(n);
  rubble::gravity_direct(sys.input(), ax, ay, 1);
  const double h = 1e-4;
  for (std::size_t i : {std::size_t{0}, std::size_t{1}, std::size_t{7}, std::size_t{30}}) {
    for (int axis = 0; axis < 2; ++axis) {
      auto& coord = axis == 0 ? sys.x : sys.y;
      const double keep = coord[i];
      coord[i] = keep + h;
      const double up = rubble::gravity_potential_energy(sys.input(), 1);
      coord[i] = keep - h;
      const double down = rubble::gravity_potential_energy(sys.input(), 1);
      coord[i] = keep;
      const double force = -(up - down) / (2 * h);
      const double expected = sys.m[i] * (axis == 0 ? ax[i] : ay[i]);
      const double scale = sys.m[i] * std::hypot(ax[i], ay[i]);
      EXPECT_NEAR(force, expected, 1e-7 * scale) << "particle " << i << " axis " << axis;
    }
  }
}

// Kick-drift-kick velocity Verlet around gravity_direct (the integrator of
// the engine's step, without contacts).
struct Kdk {
  System sys;
  std::vector<double> vx, vy, ax, ay;
  void init() {
    const std::size_t n = sys.size();
    ax.assign(n, 0);
    ay.assign(n, 0);
    rubble::gravity_direct(sys.input(), ax, ay, 1);
  }
  void step(double dt, int threads) {
    const std::size_t n = sys.size();
    for (std::size_t i = 0; i < n; ++i) {
      vx[i] += 0.5 * dt * ax[i];
      vy[i] += 0.5 * dt * ay[i];
      sys.x[i] += dt * vx[i];
      sys.y[i] += dt * vy[i];
    }
    rubble::gravity_direct(sys.input(), ax, ay, threads);
    for (std::size_t i = 0; i < n; ++i) {
      vx[i] += 0.5 * dt * ax[i];
      vy[i] += 0.5 * dt * ay[i];
    }
  }
  double energy() const {
    double k = 0;
    for (std::size_t i = 0; i < sys.size(); ++i) {
      k += 0.5 * sys.m[i] * (vx[i] * vx[i] + vy[i] * vy[i]);
    }
    return k + rubble::gravity_potential_energy(sys.input(), 1);
  }
  double angular_momentum() const {
    double l = 0;
    for (std::size_t i = 0; i < sys.size(); ++i) {
      l += sys.m[i] * (sys.x[i] * vy[i] - sys.y[i] * vx[i]);
    }
    return l;
  }
};

TEST(GravityDirect, TwoBodyCircularOrbitConservesEnergyAndAngularMomentum) {
  // Two spheres (unequal masses) on a circular orbit of separation 100 m,
  // 100 orbits of 1000 steps. Velocity Verlet is symplectic and, for a
  // circular orbit, its numerical orbit is a circle too (on which the
  // modified energy is constant): the energy error then stays at rounding
  // level (measured 1e-13) instead of the ~(omega dt)^2 / 8 = 5e-6 a generic
  // orbit would show at this step. Angular momentum is conserved to
  // rounding for any central force. The issue asks for drifts below 1e-6.
  const double m1 = 2e12, m2 = 1e12, sep = 100;
  const double omega = std::sqrt(kG * (m1 + m2) / (sep * sep * sep));
  const double x1 = -sep * m2 / (m1 + m2), x2 = sep * m1 / (m1 + m2);
  Kdk k;
  k.sys = {{x1, x2}, {0, 0}, {m1, m2}, {2.5, 5}};
  k.vx = {0, 0};
  k.vy = {omega * x1, omega * x2};
  k.init();
  const double e0 = k.energy(), l0 = k.angular_momentum();
  const double period = 2 * kPi / omega;
  const int steps_per_orbit = 1000;
  const double dt = period / steps_per_orbit;
  double worst_e = 0;
  for (int orbit = 0; orbit < 100; ++orbit) {
    for (int s = 0; s < steps_per_orbit; ++s) k.step(dt, 1);
    worst_e = std::max(worst_e, std::abs(k.energy() - e0) / std::abs(e0));
  }
  EXPECT_LT(worst_e, 1e-6);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3e", worst_e);
  RecordProperty("energy_error", buf);
  EXPECT_LT(std::abs(k.angular_momentum() - l0) / std::abs(l0), 1e-6);
  // Still on the orbit: separation within 1e-6 relative.
  EXPECT_NEAR(std::hypot(k.sys.x[1] - k.sys.x[0], k.sys.y[1] - k.sys.y[0]), sep, 1e-6 * sep);
}

// Time for a homologous cold collapse lambda'' = -C / lambda^2 from rest at
// lambda = 1 to reach lambda (radial Kepler orbit):
//   t = sqrt(1 / (2 C)) [sqrt(lambda (1 - lambda)) + arccos(sqrt(lambda))].
double homologous_collapse_time(double c, double lambda) {
  return std::sqrt(1 / (2 * c)) * (std::sqrt(lambda * (1 - lambda)) + std::acos(std::sqrt(lambda)));
}

TEST(GravityDirect, ColdDiskCollapsesOnTheFreeFallTimescale) {
  // Reference. A disk of uniform surface density has no closed-form
  // collapse: its in-plane field, 4 G Sigma (K(k) - E(k)) / k (k = r / R),
  // is not linear in r and diverges logarithmically at the edge, so the
  // collapse is not homologous. The cold disk that does collapse
  // homologously is the Maclaurin disk, Sigma = Sigma0 sqrt(1 - r^2/R^2):
  // a uniform sphere squashed into its equatorial plane (Binney & Tremaine,
  // Galactic Dynamics, 2nd ed., Sec. 2.6.1 [Kalnajs disk]), with the exactly
  // linear in-plane field g = -(pi^2 G Sigma0 / (2 R)) r = -(3 pi / 4) G M r / R^3.
  // Every radius then follows lambda'' = -C / lambda^2 with
  // C = 3 pi G M / (4 R^3): the 3D free fall of a uniform sphere with
  // G M -> (3 pi / 4) G M, t_collapse = (pi / 2) sqrt(2 R^3 / (3 pi G M)).
  // We sample it with equal masses at the cumulative-mass radii
  // M(<r) / M = 1 - (1 - r^2/R^2)^(3/2) on a sunflower (golden-angle)
  // spiral, a low-noise sampling, integrate with direct gravity and compare
  // the times at which the rms radius has shrunk to 0.8 and 0.5 of its
  // initial value with homologous_collapse_time(C, lambda).
  // Measured: 1.020 and 1.021 for N = 1000 (3% at N = 500, 1.4% at
  // N = 2000: discreteness at the rim, where Sigma -> 0). Random sampling
  // (uniform in the sphere, projected) is slower by 5% at N = 2000 and 22%
  // at N = 500: its Poisson noise seeds clumping that heats the collapse.
  // The bound is 10%; we hold 5%.
  const int n = 1000;
  const double radius = 1000, particle_radius = 1.0, m = 2e9;
  System sys;
  for (int i = 0; i < n; ++i) {
    const double q = (i + 0.5) / n;
    const double rr = radius * std::sqrt(1 - std::pow(1 - q, 2.0 / 3.0));
    const double phi = i * kPi * (3 - std::sqrt(5.0));
    sys.x.push_back(rr * std::cos(phi));
    sys.y.push_back(rr * std::sin(phi));
    sys.m.push_back(m);
    sys.r.push_back(particle_radius);
  }
  auto rms = [&] {
    double s = 0;
    for (int i = 0; i < n; ++i) {
      const auto k = static_cast<std::size_t>(i);
      s += sys.x[k] * sys.x[k] + sys.y[k] * sys.y[k];
    }
    return std::sqrt(s / n);
  };
  const double c = 3 * kPi * kG * (n * m) / (4 * radius * radius * radius);
  const double t_half = homologous_collapse_time(c, 0.5);
  const double t_80 = homologous_collapse_time(c, 0.8);

  Kdk k;
  k.sys = sys;
  k.vx.assign(static_cast<std::size_t>(n), 0);
  k.vy.assign(static_cast<std::size_t>(n), 0);
  k.init();
  sys = k.sys;
  const double r0 = rms();
  const double dt = t_half / 400;
  double t = 0, prev = r0, t_meas_half = -1, t_meas_80 = -1;
  while (t < 1.3 * t_half && t_meas_half < 0) {
    k.step(dt, 1);
    t += dt;
    sys.x = k.sys.x;
    sys.y = k.sys.y;
    const double now = rms();
    // Linear interpolation of the crossing times.
    if (t_meas_80 < 0 && now <= 0.8 * r0) {
      t_meas_80 = t - dt * (0.8 * r0 - now) / (prev - now);
    }
    if (now <= 0.5 * r0) t_meas_half = t - dt * (0.5 * r0 - now) / (prev - now);
    prev = now;
  }
  ASSERT_GT(t_meas_half, 0) << "no collapse to half the rms radius by 1.3 t_half";
  EXPECT_NEAR(t_meas_80 / t_80, 1.0, 0.05);
  EXPECT_NEAR(t_meas_half / t_half, 1.0, 0.05);
  RecordProperty("t_half_measured_over_analytic", std::to_string(t_meas_half / t_half));
}

TEST(GravityDirect, UniformDiskFieldMatchesTheThinDiskSolution) {
  // A uniform disk of small spheres on a fine triangular lattice against
  // the exact in-plane field of a uniform thin disk,
  //   g(r) = 4 G Sigma (K(k) - E(k)) / k,  k = r / R (inward),
  // (e.g. Lass & Blitzer 1983, Celest. Mech. 30, 225), averaged over rings
  // in the interior (r <= 0.7 R: the lattice's discreteness and its ragged
  // edge matter only near the rim). Tolerance 2%: the lattice edge deviates
  // from a circle by about one spacing (1/80 of R).
  const double radius = 400, spacing = 5;
  System sys;
  const double row = spacing * std::sqrt(3.0) / 2;
  for (int j = -100; j <= 100; ++j) {
    for (int i = -100; i <= 100; ++i) {
      const double px = spacing * (i + 0.5 * (j & 1)), py = row * j;
      if (px * px + py * py > radius * radius) continue;
      sys.x.push_back(px);
      sys.y.push_back(py);
      sys.m.push_back(1e8);
      sys.r.push_back(1.0);
    }
  }
  const std::size_t n = sys.size();
  const double sigma = 1e8 / (spacing * row);  // one particle per lattice cell
  std::vector<double> ax(n), ay(n);
  rubble::gravity_direct(sys.input(), ax, ay, 2);
  for (double k : {0.2, 0.4, 0.6, 0.7}) {
    double ratio = 0;
    int count = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double rr = std::hypot(sys.x[i], sys.y[i]);
      const double ki = rr / radius;
      if (std::abs(ki - k) > 0.02) continue;
      const double inward = -(ax[i] * sys.x[i] + ay[i] * sys.y[i]) / rr;
      const double exact = 4 * kG * sigma * (std::comp_ellint_1(ki) - std::comp_ellint_2(ki)) / ki;
      ratio += inward / exact;
      ++count;
    }
    ASSERT_GT(count, 10);
    EXPECT_NEAR(ratio / count, 1.0, 0.02) << "k = " << k;
  }
}

}  // namespace
