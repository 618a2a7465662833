// test_gravity_aggregate.cpp — the disk-shaped test aggregates
// (engine/src/gravity/test_aggregate.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>

#include "gravity/test_aggregate.hpp"
#include "rubble/error.hpp"

namespace {

TEST(TestAggregate, DenseNonOverlappingBidisperseDisk) {
  rubble::TestAggregateDef def;
  def.n = 1000;
  const auto a = rubble::make_test_aggregate(def);
  ASSERT_EQ(a.x.size(), 1000u);
  double area = 0;
  int large = 0;
  for (std::size_t i = 0; i < a.x.size(); ++i) {
    area += std::numbers::pi * a.radius[i] * a.radius[i];
    large += a.radius[i] == 5.0 ? 1 : 0;
    EXPECT_NEAR(a.mass[i], 3400 * 4.0 / 3 * std::numbers::pi * std::pow(a.radius[i], 3),
                1e-9 * a.mass[i]);
    // Inside the disk (up to rounding of the projection).
    EXPECT_LE(std::hypot(a.x[i], a.y[i]) + a.radius[i], a.disk_radius * (1 + 1e-12)) << i;
  }
  EXPECT_EQ(large, 500);
  EXPECT_NEAR(area / (std::numbers::pi * a.disk_radius * a.disk_radius), 0.77, 1e-12);
  EXPECT_LE(a.max_overlap, 0.0);
  // Brute-force overlap check (the generator's own check uses its grid).
  for (std::size_t i = 0; i < a.x.size(); ++i) {
    for (std::size_t j = i + 1; j < a.x.size(); ++j) {
      ASSERT_GE(std::hypot(a.x[j] - a.x[i], a.y[j] - a.y[i]), a.radius[i] + a.radius[j])
          << i << " " << j;
    }
  }
}

TEST(TestAggregate, DeterministicPerSeed) {
  rubble::TestAggregateDef def;
  def.n = 500;
  const auto a = rubble::make_test_aggregate(def);
  const auto b = rubble::make_test_aggregate(def);
  EXPECT_EQ(std::memcmp(a.x.data(), b.x.data(), a.x.size() * sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(a.y.data(), b.y.data(), a.y.size() * sizeof(double)), 0);
  def.seed = 2;
  const auto c = rubble::make_test_aggregate(def);
  EXPECT_NE(a.x[0], c.x[0]);
}

TEST(TestAggregate, RejectsBadDefinitions) {
  rubble::TestAggregateDef def;
  def.n = 0;
  EXPECT_THROW(rubble::make_test_aggregate(def), rubble::Error);
  def.n = 10;
  def.filling = 0.9;
  EXPECT_THROW(rubble::make_test_aggregate(def), rubble::Error);
  def.filling = 0.5;
  def.small_radius = -1;
  EXPECT_THROW(rubble::make_test_aggregate(def), rubble::Error);
}

}  // namespace
