// test_stress.cpp — particle-scale stress tensor (paper eq. 3).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <vector>

#include "analysis_packings.hpp"
#include "rubble/analysis.hpp"
#include "rubble/error.hpp"

namespace {

using rubble::test::Packing;

rubble::StressInput input_of(const Packing& p) {
  return rubble::StressInput{p.r, p.J, p.w, p.tq, p.contacts};
}

std::vector<double> stress_of(const Packing& p, double scale = 1.0) {
  rubble::QuadronTessellation t;
  rubble::compute_quadrons(p.x, p.y, p.r, p.contacts, t);
  std::vector<double> s(4 * p.size());
  rubble::particle_stress(input_of(p), t.area, scale, s);
  return s;
}

TEST(Stress, UniformlyCompressedHexagonalPacking) {
  // Spacing a < 2r, every contact pushing with fn = F. An interior particle
  // has 6 contacts at a/2 along n = (cos 60k, sin 60k): M = -F a/2 sum n (x) n
  // = -3 F a/2 I over its area sqrt(3)/2 a^2, so sigma = -(sqrt(3) F / a) I.
  const double r = 5.0, a = 9.99, F = 1.2e6;
  const Packing p = rubble::test::hex_parallelogram(7, 7, a, r, F);
  for (const rubble::Contact& c : p.contacts) ASSERT_NEAR(c.overlap, 2 * r - a, 1e-9);
  const std::vector<double> s = stress_of(p);
  rubble::QuadronTessellation t;
  rubble::compute_quadrons(p.x, p.y, p.r, p.contacts, t);
  const double expected = -std::sqrt(3.0) * F / a;
  int interior = 0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (t.coordination[k] != 6) continue;
    ++interior;
    // Relative 1e-12: six products and one division, each exact to 1 ulp.
    EXPECT_NEAR(s[4 * k + 0], expected, 1e-12 * std::abs(expected)) << k;
    EXPECT_NEAR(s[4 * k + 3], expected, 1e-12 * std::abs(expected)) << k;
    EXPECT_NEAR(s[4 * k + 1], 0.0, 1e-12 * std::abs(expected)) << k;
    EXPECT_NEAR(s[4 * k + 2], 0.0, 1e-12 * std::abs(expected)) << k;
  }
  EXPECT_EQ(interior, 25);
  // The nondimensional stress is the SI one over sigma0.
  const std::vector<double> sn = stress_of(p, 1.0 / 250.0);
  for (std::size_t k = 0; k < s.size(); ++k) {
    if (std::isnan(s[k])) continue;
    EXPECT_NEAR(sn[k], s[k] / 250.0, 1e-15 * std::abs(s[k]));
  }
}

TEST(Stress, StaticPackingSymmetricAndVirial) {
  // Normal forces only, at rest: each particle's tensor is a sum of
  // n (x) n terms, symmetric to rounding; sum_p sigma_p A_p (plus the
  // moments of particles without area) is the total contact virial
  // sum_c f_ij (x) (x_j - x_i).
  const Packing p = rubble::test::disordered(20, 18, 10.0, 11, 0.1, 3.0e5);
  rubble::QuadronTessellation t;
  rubble::compute_quadrons(p.x, p.y, p.r, p.contacts, t);
  std::vector<double> s(4 * p.size()), m(4 * p.size());
  rubble::particle_stress(input_of(p), t.area, 1.0, s);
  rubble::stress_moment(input_of(p), m);

  std::array<double, 4> sum{}, virial{};
  double scale = 0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    const double norm = std::abs(m[4 * k]) + std::abs(m[4 * k + 3]);
    scale = std::max(scale, norm);
    // Rounding of a few products of size |M|: 1e-13 |M|.
    EXPECT_NEAR(m[4 * k + 1], m[4 * k + 2], 1e-13 * norm + 1e-300) << k;
    for (int c = 0; c < 4; ++c) {
      sum[c] += t.area[k] > 0 ? s[4 * k + c] * t.area[k] : m[4 * k + c];
    }
  }
  for (const rubble::Contact& c : p.contacts) {
    const double fx = -c.fn * c.nx - c.ft * c.ny, fy = -c.fn * c.ny + c.ft * c.nx;
    const double lx = p.x[c.j] - p.x[c.i], ly = p.y[c.j] - p.y[c.i];
    virial[0] += fx * lx;
    virial[1] += fx * ly;
    virial[2] += fy * lx;
    virial[3] += fy * ly;
  }
  // Sums of ~1000 terms: 1e-12 of the largest entry.
  const double tol = 1e-12 * scale * static_cast<double>(p.contacts.size());
  for (int c = 0; c < 4; ++c) EXPECT_NEAR(sum[c], virial[c], tol) << c;
  EXPECT_LT(virial[0], 0.0);  // compression is negative
}

TEST(Stress, VirialWithTangentialForces) {
  // With friction the per-particle tensor is not symmetric, but the sum of
  // the contact moments is still the virial with the full force.
  Packing p = rubble::test::disordered(12, 12, 1.0, 5, 0.1, 2.0);
  for (std::size_t c = 0; c < p.contacts.size(); ++c) {
    p.contacts[c].ft = 0.3 * p.contacts[c].fn * ((c % 3 == 0) ? -1.0 : 1.0);
  }
  std::vector<double> m(4 * p.size());
  rubble::stress_moment(input_of(p), m);
  std::array<double, 4> sum{}, virial{};
  for (std::size_t k = 0; k < p.size(); ++k) {
    for (int c = 0; c < 4; ++c) sum[c] += m[4 * k + c];
  }
  for (const rubble::Contact& c : p.contacts) {
    const double fx = -c.fn * c.nx - c.ft * c.ny, fy = -c.fn * c.ny + c.ft * c.nx;
    const double l = p.r[c.i] + p.r[c.j] - c.overlap;
    virial[0] += fx * l * c.nx;
    virial[1] += fx * l * c.ny;
    virial[2] += fy * l * c.nx;
    virial[3] += fy * l * c.ny;
  }
  for (int c = 0; c < 4; ++c) EXPECT_NEAR(sum[c], virial[c], 1e-10) << c;
  EXPECT_GT(std::abs(sum[1] - sum[2]), 1e-3);  // friction makes it asymmetric
}

TEST(Stress, SingleContactByHand) {
  // n = (1, 0), fn = 2, ft = 3: f on i = (-2, 3) at r_i = (R_i, 0) with
  // R_i = r_i - overlap/2; on j, -f at (-R_j, 0).
  Packing p;
  p.add(0, 0, 1.0);
  p.add(1.9, 0, 1.0);
  p.link(0, 1, 2.0, 3.0);
  std::vector<double> m(8);
  rubble::stress_moment(input_of(p), m);
  const double Ri = 1.0 - 0.05;
  EXPECT_DOUBLE_EQ(m[0], -2 * Ri);
  EXPECT_DOUBLE_EQ(m[1], 0.0);
  EXPECT_DOUBLE_EQ(m[2], 3 * Ri);
  EXPECT_DOUBLE_EQ(m[3], 0.0);
  EXPECT_DOUBLE_EQ(m[4], -2 * Ri);
  EXPECT_DOUBLE_EQ(m[6], 3 * Ri);
}

TEST(Stress, SpinningParticleGetsExactlyItsInertialTerms) {
  // A free particle (no contacts) has M = J w^2 I exactly and, owning no
  // area, an undefined stress. In a ring where it has 2 force-free contacts
  // its stress is exactly J w^2 / A on the diagonal and +-tau / A off it.
  Packing p;
  p.add(0, 0, 1.0);
  p.w[0] = 3.7;
  p.tq[0] = 0.25;
  std::vector<double> m(4), s(4);
  rubble::stress_moment(input_of(p), m);
  const double spin = p.J[0] * p.w[0] * p.w[0];
  EXPECT_EQ(m[0], spin);
  EXPECT_EQ(m[3], spin);
  EXPECT_EQ(m[1], 0.25);
  EXPECT_EQ(m[2], -0.25);
  const std::vector<double> no_area{0.0};
  rubble::particle_stress(input_of(p), no_area, 1.0, s);
  for (double v : s) EXPECT_TRUE(std::isnan(v));

  Packing ring = rubble::test::hex_hexagon(1, 2.0, 1.0, true);  // 6 particles, a ring
  ring.w[2] = -1.3;
  ring.tq[2] = 0.5;
  rubble::QuadronTessellation t;
  rubble::compute_quadrons(ring.x, ring.y, ring.r, ring.contacts, t);
  ASSERT_EQ(t.coordination[2], 2);
  ASSERT_GT(t.area[2], 0.0);
  std::vector<double> sr(4 * ring.size());
  rubble::particle_stress(input_of(ring), t.area, 1.0, sr);
  const double spin2 = ring.J[2] * ring.w[2] * ring.w[2];
  EXPECT_EQ(sr[8 + 0], spin2 / t.area[2]);
  EXPECT_EQ(sr[8 + 3], spin2 / t.area[2]);
  EXPECT_EQ(sr[8 + 1], 0.5 / t.area[2]);
  EXPECT_EQ(sr[8 + 2], -0.5 / t.area[2]);
}

TEST(Stress, RattlersAreUndefined) {
  const Packing p = rubble::test::disordered(14, 14, 1.0, 3, 0.15);
  rubble::QuadronTessellation t;
  rubble::compute_quadrons(p.x, p.y, p.r, p.contacts, t);
  const std::vector<double> s = stress_of(p);
  int rattlers = 0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (!t.rattler[k]) continue;
    ++rattlers;
    for (int c = 0; c < 4; ++c) EXPECT_TRUE(std::isnan(s[4 * k + c])) << k;
  }
  EXPECT_GT(rattlers, 0);
}

TEST(Stress, DeterministicBits) {
  Packing p = rubble::test::disordered(18, 18, 1.0, 9, 0.1);
  for (std::size_t k = 0; k < p.size(); ++k) {
    p.w[k] = 0.01 * static_cast<double>(k % 7);
    p.tq[k] = 1e-3 * static_cast<double>(k % 5);
  }
  const std::vector<double> a = stress_of(p), b = stress_of(p);
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)), 0);
}

TEST(Stress, RejectsBadInput) {
  Packing p = rubble::test::hex_parallelogram(3, 3, 2.0, 1.0, 1.0);
  std::vector<double> small(3);
  EXPECT_THROW(rubble::stress_moment(input_of(p), small), rubble::Error);
  std::vector<double> out(4 * p.size()), area(2);
  EXPECT_THROW(rubble::particle_stress(input_of(p), area, 1.0, out), rubble::Error);
  rubble::Units u;
  u.sigma0 = 0;
  EXPECT_THROW(rubble::nondimensional_stress_scale(u), rubble::Error);
  u.sigma0 = 4;
  EXPECT_EQ(rubble::nondimensional_stress_scale(u), 0.25);
}

}  // namespace
