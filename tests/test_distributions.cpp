// test_distributions.cpp — rubble::generate_diameters (distributions.cpp):
// the paper's size distributions (Sec. 3.1). Bi-disperse gives equal numbers
// of 5 m and 10 m; the power law P(>d) ~ d^-3 truncated to [5, 10] m and
// [5, 15] m follows the analytic truncated CDF (Kolmogorov-Smirnov); the
// [5, 15] m draw stops at the requested total mass; draws are seeded.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <vector>

#include "rubble/aggregate.hpp"
#include "rubble/error.hpp"

namespace rubble {
namespace {

ParticleSpec bidisperse(int count) {
  ParticleSpec p;
  p.distribution = "bidisperse";
  p.count = count;
  p.diameters = {5.0, 10.0};
  return p;
}

ParticleSpec powerlaw(double d_min, double d_max, int count) {
  ParticleSpec p;
  p.distribution = "powerlaw";
  p.d_min = d_min;
  p.d_max = d_max;
  p.exponent = 3.0;
  p.count = count;
  return p;
}

// Analytic CDF of the truncated power law, P(<= d) = 1 - P(> d) with
// P(> d) = (d^-a - d_max^-a) / (d_min^-a - d_max^-a) on [d_min, d_max].
double truncated_cdf(double d, double d_min, double d_max, double a) {
  const double lo = std::pow(d_max, -a), hi = std::pow(d_min, -a);
  return (hi - std::pow(d, -a)) / (hi - lo);
}

// Kolmogorov-Smirnov statistic D_n = sup_d |F_n(d) - F(d)| of a sample
// against a continuous CDF (both one-sided gaps at every order statistic).
template <class Cdf>
double ks_statistic(std::vector<double> sample, Cdf cdf) {
  std::sort(sample.begin(), sample.end());
  const double n = static_cast<double>(sample.size());
  double d = 0;
  for (std::size_t k = 0; k < sample.size(); ++k) {
    const double f = cdf(sample[k]);
    d = std::max({d, static_cast<double>(k + 1) / n - f, f - static_cast<double>(k) / n});
  }
  return d;
}

// Asymptotic KS critical value at significance alpha (Smirnov 1948):
// P(sqrt(n) D_n > c) = alpha with c = sqrt(-ln(alpha/2)/2); at n = 20000 the
// asymptotic form is exact to far better than the margins used here.
double ks_critical(double alpha, std::size_t n) {
  return std::sqrt(-0.5 * std::log(0.5 * alpha)) / std::sqrt(static_cast<double>(n));
}

constexpr double kAlpha = 1e-3;  // significance of the KS tests
constexpr int kSamples = 20000;  // D_crit = 0.0138: sensitive to a 2% CDF error

TEST(Distributions, BidisperseGivesEqualNumbersOfEachDiameter) {
  const Material mat;
  for (int count : {8, 500, 3000}) {
    const std::vector<double> d = generate_diameters(bidisperse(count), mat, 7);
    ASSERT_EQ(d.size(), static_cast<std::size_t>(count));
    std::map<double, int> histogram;
    for (double v : d) ++histogram[v];
    // Exactly the two diameters, bit for bit, in equal numbers.
    ASSERT_EQ(histogram.size(), 2u) << count;
    EXPECT_EQ(histogram[5.0], count / 2);
    EXPECT_EQ(histogram[10.0], count / 2);
  }
  // An odd count differs by one at most.
  const std::vector<double> odd = generate_diameters(bidisperse(501), mat, 7);
  const auto n5 = std::count(odd.begin(), odd.end(), 5.0);
  const auto n10 = std::count(odd.begin(), odd.end(), 10.0);
  EXPECT_EQ(n5 + n10, 501);
  EXPECT_LE(std::abs(n5 - n10), 1);
}

TEST(Distributions, BidisperseIsShuffled) {
  // The order is seeded random, not 5, 10, 5, 10, ...: the formation places
  // particles in this order, so an alternating list would place the sizes
  // in a pattern. Count changes of diameter between neighbours: a random
  // order of 250 + 250 has ~250 +- 11, the unshuffled cycle 499.
  const std::vector<double> d = generate_diameters(bidisperse(500), Material{}, 3);
  int changes = 0;
  for (std::size_t k = 1; k < d.size(); ++k) changes += d[k] != d[k - 1];
  EXPECT_GT(changes, 200);
  EXPECT_LT(changes, 300);
}

TEST(Distributions, MoreDiametersAreCycled) {
  ParticleSpec p = bidisperse(300);
  p.diameters = {4.0, 6.0, 8.0};
  const std::vector<double> d = generate_diameters(p, Material{}, 1);
  for (double v : {4.0, 6.0, 8.0}) EXPECT_EQ(std::count(d.begin(), d.end(), v), 100) << v;
}

// KS test of a power-law draw against its truncated CDF, and a power check:
// the same sample is rejected against a CDF with a wrong exponent, so the
// test can fail.
void expect_powerlaw(double d_min, double d_max, std::uint64_t seed) {
  SCOPED_TRACE(testing::Message() << "[" << d_min << ", " << d_max << "] m");
  const std::vector<double> d =
      generate_diameters(powerlaw(d_min, d_max, kSamples), Material{}, seed);
  ASSERT_EQ(d.size(), static_cast<std::size_t>(kSamples));
  EXPECT_GE(*std::min_element(d.begin(), d.end()), d_min);
  EXPECT_LE(*std::max_element(d.begin(), d.end()), d_max);
  const double crit = ks_critical(kAlpha, d.size());
  const double ks = ks_statistic(d, [&](double x) { return truncated_cdf(x, d_min, d_max, 3.0); });
  EXPECT_LT(ks, crit) << "KS statistic " << ks << " rejects P(>d) ~ d^-3 at alpha = " << kAlpha;
  // Exponents 2.5 and 3.5 are rejected: their CDFs differ from d^-3's by
  // 0.035-0.055 near the median, 2.5-4 times crit.
  for (double wrong : {2.5, 3.5}) {
    const double ks_wrong =
        ks_statistic(d, [&](double x) { return truncated_cdf(x, d_min, d_max, wrong); });
    EXPECT_GT(ks_wrong, crit) << "exponent " << wrong << " not rejected";
  }
}

TEST(Distributions, PowerLawFollowsTruncatedCdf5To10) {
  expect_powerlaw(5.0, 10.0, 11);
}

TEST(Distributions, PowerLawFollowsTruncatedCdf5To15) {
  expect_powerlaw(5.0, 15.0, 12);
}

TEST(Distributions, PowerLawReachesTotalMassWithinOneParticle) {
  // The paper's [5, 15] m aggregate has the mass of the bi-disperse one:
  // here that of 1500 + 1500 spheres of d = 5 and 10 m.
  const Material mat;
  const double target = 1500 * (sphere_mass(mat, 2.5) + sphere_mass(mat, 5.0));
  ParticleSpec p = powerlaw(5.0, 15.0, 0);
  p.total_mass = target;
  const std::vector<double> d = generate_diameters(p, mat, 5);
  double mass = 0, largest = 0;
  for (double v : d) {
    mass += sphere_mass(mat, 0.5 * v);
    largest = std::max(largest, sphere_mass(mat, 0.5 * v));
  }
  // Draws stop as soon as the target is reached: at or above it, and short
  // of it without the last particle (whichever that was, its mass is at most
  // the largest one's).
  EXPECT_GE(mass, target);
  EXPECT_LT(mass - target, largest);
  // The number follows from the mean mass of the law: <d^3> = ln 3 /
  // ((5^-3 - 15^-3)/3) = 428 m^3 against 562.5 m^3 for the bi-disperse
  // mix, so ~3945 particles, with a spread of ~70 (sd of d^3 489 m^3 over
  // sqrt(3945) draws); [3600, 4300] is +-5 sd, and a broken stop rule (one
  // particle, or count draws) is far outside.
  EXPECT_GT(d.size(), 3600u);
  EXPECT_LT(d.size(), 4300u);
}

TEST(Distributions, SameSeedSameSizesOtherSeedOtherSizes) {
  const Material mat;
  const ParticleSpec pl = powerlaw(5.0, 15.0, 1000);
  EXPECT_EQ(generate_diameters(pl, mat, 42), generate_diameters(pl, mat, 42));
  const std::vector<double> a = generate_diameters(pl, mat, 42);
  const std::vector<double> b = generate_diameters(pl, mat, 43);
  ASSERT_EQ(a.size(), b.size());
  int same = 0;
  for (std::size_t k = 0; k < a.size(); ++k) same += a[k] == b[k];
  EXPECT_LT(same, 10) << "another seed gives (almost) the same sizes";
  // Bi-disperse: the same multiset, in another order.
  const ParticleSpec bi = bidisperse(500);
  EXPECT_EQ(generate_diameters(bi, mat, 1), generate_diameters(bi, mat, 1));
  EXPECT_NE(generate_diameters(bi, mat, 1), generate_diameters(bi, mat, 2));
}

TEST(Distributions, NoDistributionIsRefused) {
  ParticleSpec p;
  p.count = 10;
  EXPECT_THROW(generate_diameters(p, Material{}, 1), Error);
}

}  // namespace
}  // namespace rubble
