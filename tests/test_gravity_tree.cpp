// test_gravity_tree.cpp — the Barnes-Hut quadtree
// (engine/src/gravity/gravity_tree.cpp): accuracy against direct summation,
// determinism, degenerate inputs, and no allocation after warm-up.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <new>
#include <vector>

#include "gravity/test_aggregate.hpp"
#include "rubble/aggregate.hpp"
#include "rubble/error.hpp"
#include "rubble/gravity.hpp"

// Counting global allocator: every operator new in this test binary passes
// here, so a test can assert that a call allocates nothing. (GCC flags
// free() of memory from a replaced operator new as a mismatch; for a
// replacement allocator built on malloc that is exactly right.)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
namespace {
std::atomic<long> g_allocations{0};
}
void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}

namespace {

constexpr double kG = 6.674e-11;

const rubble::TestAggregate& aggregate3000() {
  static const rubble::TestAggregate a = rubble::make_test_aggregate({});
  return a;
}

struct Errors {
  double median = 0, p99 = 0, max = 0;
};

// Relative force error per particle, |a_tree - a_direct| / |a_direct|
// (what the thresholds refer to), summarised over all particles.
Errors relative_errors(const rubble::TestAggregate& a, double theta, int order) {
  const std::size_t n = a.x.size();
  const rubble::GravityInput in{a.x, a.y, a.mass, a.radius, kG};
  std::vector<double> dx(n), dy(n), tx(n), ty(n);
  rubble::gravity_direct(in, dx, dy, 2);
  rubble::GravityTree tree;
  tree.set_order(order);
  tree.accelerations(in, theta, tx, ty, 2);
  std::vector<double> e(n);
  for (std::size_t i = 0; i < n; ++i) {
    e[i] = std::hypot(tx[i] - dx[i], ty[i] - dy[i]) / std::hypot(dx[i], dy[i]);
  }
  std::sort(e.begin(), e.end());
  return {e[n / 2], e[static_cast<std::size_t>(0.99 * static_cast<double>(n))], e[n - 1]};
}

TEST(GravityTree, MeetsTheAccuracyTargetsAtThetaHalf) {
  // Issue 4: median < 1e-4, 99th percentile < 1e-3 at theta = 0.5 on the
  // 3000-particle bi-disperse disk (phi = 0.77). Measured with the default
  // expansion (order 4): median 1.84e-5, p99 2.59e-4 (groups of 16 Morton-
  // consecutive particles); issue 12 allows no step back from the figures
  // before it (groups = leaves: 2.38e-5, 3.13e-4).
  const Errors e = relative_errors(aggregate3000(), 0.5, 4);
  EXPECT_LT(e.median, 1e-4);
  EXPECT_LT(e.p99, 1e-3);
  EXPECT_LE(e.median, 2.38e-5);
  EXPECT_LE(e.p99, 3.13e-4);
  RecordProperty("median", std::to_string(e.median));
  RecordProperty("p99", std::to_string(e.p99));
}

TEST(GravityTree, HigherOrdersAndSmallerThetaAreMoreAccurate) {
  // The quadrupole-only expansion (order 2) is kept for comparison: for
  // flat cells its truncation error is systematic and adds up (see
  // gravity_tree.cpp), so it misses the median target at theta = 0.5
  // (measured 7e-4) and order 4 improves on it by more than 10x.
  const auto& a = aggregate3000();
  const Errors o2 = relative_errors(a, 0.5, 2);
  const Errors o3 = relative_errors(a, 0.5, 3);
  const Errors o4 = relative_errors(a, 0.5, 4);
  EXPECT_LT(o3.median, o2.median);
  EXPECT_LT(10 * o4.median, o2.median);
  const Errors tight = relative_errors(a, 0.3, 4);
  const Errors loose = relative_errors(a, 0.7, 4);
  EXPECT_LT(tight.median, o4.median);
  EXPECT_LT(o4.median, loose.median);
  // Quadrupole order still converges with theta: error ~ theta^3.
  const Errors o2_tight = relative_errors(a, 0.3, 2);
  EXPECT_LT(o2_tight.median, o2.median / 3);
}

TEST(GravityTree, BitwiseIdenticalForOneAndTwoThreadsAndRepeatedCalls) {
  const auto& a = aggregate3000();
  const std::size_t n = a.x.size();
  const rubble::GravityInput in{a.x, a.y, a.mass, a.radius, kG};
  for (int order : {2, 4}) {
    rubble::GravityTree tree;
    tree.set_order(order);
    std::vector<double> ax1(n), ay1(n), ax2(n), ay2(n), ax3(n), ay3(n);
    tree.accelerations(in, 0.5, ax1, ay1, 1);
    tree.accelerations(in, 0.5, ax2, ay2, 2);
    rubble::GravityTree fresh;
    fresh.set_order(order);
    fresh.accelerations(in, 0.5, ax3, ay3, 2);
    EXPECT_EQ(std::memcmp(ax1.data(), ax2.data(), n * sizeof(double)), 0) << order;
    EXPECT_EQ(std::memcmp(ay1.data(), ay2.data(), n * sizeof(double)), 0) << order;
    EXPECT_EQ(std::memcmp(ax1.data(), ax3.data(), n * sizeof(double)), 0) << order;
    EXPECT_EQ(std::memcmp(ay1.data(), ay3.data(), n * sizeof(double)), 0) << order;
  }
}

// The sort order is the one by (Morton key, index) whichever way it is
// found: an insertion sort from the previous call's order (within a run the
// particles move little, so it is nearly sorted), or the radix sort (a
// fresh tree, or a previous order too far off). A is the aggregate with
// particle k put 2 mm (8 Morton cells) beside particle m = n - 1 - k for a
// few k; B is A with those k moved onto their m (equal keys: index order
// decides, k first, although A's order had m first) and every other
// particle moved by up to 1 mm. The tree that saw A first sorts B from A's
// order, the one that saw the mirrored aggregate first exceeds the
// insertion budget and radix-sorts: both must match a fresh tree bit for
// bit.
TEST(GravityTree, TheSortOrderDoesNotDependOnThePreviousCall) {
  const auto& a = aggregate3000();
  const std::size_t n = a.x.size();
  std::vector<double> ax_a = a.x, ay_a = a.y, cx(n), cy(n);
  std::vector<std::size_t> moved;
  for (std::size_t k = 100; k < 1500; k += 37) moved.push_back(k);
  for (std::size_t k : moved) {
    ax_a[k] = a.x[n - 1 - k] + 2e-3;
    ay_a[k] = a.y[n - 1 - k];
  }
  std::vector<double> bx = ax_a, by = ay_a;
  rubble::Random rng(3);
  for (std::size_t k = 0; k < n; ++k) {
    bx[k] += 2e-3 * (rng.uniform() - 0.5);
    by[k] += 2e-3 * (rng.uniform() - 0.5);
    cx[k] = -a.x[k];
    cy[k] = -a.y[k];
  }
  for (std::size_t k : moved) {
    bx[k] = bx[n - 1 - k];
    by[k] = by[n - 1 - k];
  }
  const rubble::GravityInput in_a{ax_a, ay_a, a.mass, a.radius, kG};
  const rubble::GravityInput in_b{bx, by, a.mass, a.radius, kG};
  const rubble::GravityInput in_c{cx, cy, a.mass, a.radius, kG};
  std::vector<double> ax(n), ay(n), rx(n), ry(n);
  rubble::GravityTree fresh;
  fresh.accelerations(in_b, 0.5, rx, ry, 1);
  EXPECT_TRUE(fresh.stats().radix_sorted);
  for (const rubble::GravityInput* before : {&in_a, &in_c}) {
    rubble::GravityTree tree;
    tree.accelerations(*before, 0.5, ax, ay, 1);
    EXPECT_TRUE(tree.stats().radix_sorted);
    tree.accelerations(in_b, 0.5, ax, ay, 2);
    // The path each tree took: from A's order by insertion, from the
    // mirrored one by the radix sort.
    EXPECT_EQ(tree.stats().radix_sorted, before == &in_c);
    EXPECT_EQ(std::memcmp(ax.data(), rx.data(), n * sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(ay.data(), ry.data(), n * sizeof(double)), 0);
  }
}

TEST(GravityTree, NoAllocationAfterWarmUp) {
  const auto& a = aggregate3000();
  const std::size_t n = a.x.size();
  const rubble::GravityInput in{a.x, a.y, a.mass, a.radius, kG};
  std::vector<double> ax(n), ay(n);
  rubble::GravityTree tree;
  tree.reserve(static_cast<int>(n));
  tree.accelerations(in, 0.5, ax, ay, 2);  // warm-up: per-thread lists, OpenMP team
  tree.accelerations(in, 0.5, ax, ay, 1);
  const long before = g_allocations.load();
  for (int k = 0; k < 3; ++k) {
    tree.accelerations(in, 0.5, ax, ay, 2);
    tree.accelerations(in, 0.7, ax, ay, 1);
  }
  // A smaller N reuses the buffers.
  tree.accelerations({std::span(a.x).first(100), std::span(a.y).first(100),
                      std::span(a.mass).first(100), std::span(a.radius).first(100), kG},
                     0.5, ax, ay, 2);
  EXPECT_EQ(g_allocations.load() - before, 0);
}

TEST(GravityTree, CoincidentAndClusteredParticlesStayFinite) {
  // 300 particles at one point (a bucket leaf far beyond leaf_size, since
  // equal Morton keys cannot split), 300 in a 1 mm cluster, and a ring
  // around them: no infinite recursion, no inf/NaN, and the result agrees
  // with direct summation (the coincident ones all land in exact pairs).
  std::vector<double> x, y, m, r;
  for (int i = 0; i < 300; ++i) {
    x.push_back(10);
    y.push_back(-4);
    m.push_back(1e9);
    r.push_back(2.5);
  }
  for (int i = 0; i < 300; ++i) {
    x.push_back(-50 + 1e-3 * (i % 17) / 17);
    y.push_back(20 + 1e-3 * (i % 13) / 13);
    m.push_back(2e9);
    r.push_back(5);
  }
  for (int i = 0; i < 200; ++i) {
    const double phi = 2 * 3.141592653589793 * i / 200;
    x.push_back(300 * std::cos(phi));
    y.push_back(300 * std::sin(phi));
    m.push_back(1e9);
    r.push_back(2.5);
  }
  const std::size_t n = x.size();
  const rubble::GravityInput in{x, y, m, r, kG};
  std::vector<double> tx(n), ty(n), dx(n), dy(n);
  rubble::GravityTree tree;
  tree.accelerations(in, 0.5, tx, ty, 2);
  rubble::gravity_direct(in, dx, dy, 2);
  double scale = 0;
  for (std::size_t i = 0; i < n; ++i) scale = std::max(scale, std::hypot(dx[i], dy[i]));
  for (std::size_t i = 0; i < n; ++i) {
    ASSERT_TRUE(std::isfinite(tx[i]) && std::isfinite(ty[i])) << i;
    // Multipole truncation at theta = 0.5, order 4, relative to the
    // largest acceleration (the coincident block's own field is ~0).
    EXPECT_NEAR(tx[i], dx[i], 1e-3 * scale) << i;
    EXPECT_NEAR(ty[i], dy[i], 1e-3 * scale) << i;
  }
  EXPECT_LE(tree.stats().depth, 21);
}

TEST(GravityTree, FarOutlierKeepsTheSinglePrecisionFarFieldAccurate) {
  // The far field runs in float in units of the box of all centres
  // (gravity_tree.cpp, cell_term): one particle 1e8 m away (an escaper
  // after years of flight) makes that box 4e5 times the 3000-particle
  // aggregate, so the aggregate's cells have scaled moments far below 1
  // (and its Morton keys collapse into a few coarse cells: depth 5, 45
  // cell and 725 pair terms per particle). The accelerations must stay
  // finite and keep the accuracy stated at theta = 0.5 for the aggregate
  // (measured here: median 9.5e-6, p99 2.3e-4; bounds as in
  // MeetsTheAccuracyTargetsAtThetaHalf with 35% margin). The outlier's group
  // holds aggregate particles, so all its terms are near field: float
  // rounding only (measured 1.9e-7; bound 1e-6).
  rubble::TestAggregate a = aggregate3000();
  a.x.push_back(1e8);
  a.y.push_back(0);
  a.radius.push_back(2.5);
  a.mass.push_back(a.mass[1]);
  const std::size_t n = a.x.size();
  const rubble::GravityInput in{a.x, a.y, a.mass, a.radius, kG};
  std::vector<double> dx(n), dy(n), tx(n), ty(n);
  rubble::gravity_direct(in, dx, dy, 1);
  rubble::GravityTree tree;
  tree.accelerations(in, 0.5, tx, ty, 1);
  std::vector<double> e(n - 1);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    ASSERT_TRUE(std::isfinite(tx[i]) && std::isfinite(ty[i]));
    e[i] = std::hypot(tx[i] - dx[i], ty[i] - dy[i]) / std::hypot(dx[i], dy[i]);
  }
  std::sort(e.begin(), e.end());
  EXPECT_LT(e[e.size() / 2], 2.5e-5);
  EXPECT_LT(e[(99 * e.size()) / 100], 3.5e-4);
  const double out =
      std::hypot(tx[n - 1] - dx[n - 1], ty[n - 1] - dy[n - 1]) / std::hypot(dx[n - 1], dy[n - 1]);
  EXPECT_LT(out, 1e-6);
}

TEST(GravityTree, AllParticlesAtOnePoint) {
  std::vector<double> x(50, 1.0), y(50, 2.0), m(50, 1e9), r(50, 1.0);
  std::vector<double> ax(50, 7), ay(50, 7);
  rubble::GravityTree tree;
  tree.accelerations({x, y, m, r, kG}, 0.5, ax, ay, 2);
  for (std::size_t i = 0; i < 50; ++i) {
    EXPECT_EQ(ax[i], 0.0);
    EXPECT_EQ(ay[i], 0.0);
  }
}

TEST(GravityTree, TouchingPairIsExact) {
  // Near pairs use the exact law, G m / s^2 for two touching spheres, in
  // single precision (gravity_tree.cpp, the near field): a 24-bit
  // significand and ~6 roundings (offset, square, sum, sqrt, cube,
  // division) bound the relative error by ~6 * 2^-24 = 3.6e-7; 1e-6 allows
  // for the mass and radius rounded to float.
  std::vector<double> x{0, 7.5}, y{0, 0}, m{1e9, 2e9}, r{5, 2.5};
  std::vector<double> ax(2), ay(2);
  rubble::GravityTree tree;
  tree.accelerations({x, y, m, r, kG}, 0.5, ax, ay, 1);
  EXPECT_NEAR(ax[0], kG * 2e9 / (7.5 * 7.5), 1e-6 * kG * 2e9 / (7.5 * 7.5));
  EXPECT_NEAR(ax[1], -kG * 1e9 / (7.5 * 7.5), 1e-6 * kG * 1e9 / (7.5 * 7.5));
}

TEST(GravityTree, SmallInputs) {
  rubble::GravityTree tree;
  std::vector<double> ax(1, 3), ay(1, 3);
  std::vector<double> one{4.0}, mass{1e9}, rad{1.0};
  tree.accelerations({one, one, mass, rad, kG}, 0.5, ax, ay, 1);
  EXPECT_EQ(ax[0], 0.0);
  EXPECT_EQ(ay[0], 0.0);
  std::vector<double> none;
  tree.accelerations({none, none, none, none, kG}, 0.5, std::span<double>{}, std::span<double>{},
                     2);
}

TEST(GravityTree, RejectsBadArguments) {
  rubble::GravityTree tree;
  std::vector<double> v(4, 1.0), w(3, 1.0), out(4);
  EXPECT_THROW(tree.accelerations({v, v, v, w, kG}, 0.5, out, out, 1), rubble::Error);
  EXPECT_THROW(tree.accelerations({v, v, v, v, kG}, 0.0, out, out, 1), rubble::Error);
  EXPECT_THROW(tree.accelerations({v, v, v, v, kG}, 0.5, out, out, 0), rubble::Error);
  EXPECT_THROW(tree.set_order(5), rubble::Error);
  EXPECT_THROW(tree.set_leaf_size(0), rubble::Error);
}

TEST(GravityTree, ScalesBetterThanDirect) {
  // Work, not time: from N = 2000 to 8000 the terms per particle of direct
  // summation grow 4x; the tree's grow like log N (measured 352 -> 428,
  // 1.2x), and at N = 8000 they are a small fraction of N (a timing-free
  // check of O(N log N)).
  auto terms_per_particle = [](int n) {
    rubble::TestAggregateDef def;
    def.n = n;
    const auto a = rubble::make_test_aggregate(def);
    std::vector<double> ax(a.x.size()), ay(a.x.size());
    rubble::GravityTree tree;
    tree.accelerations({a.x, a.y, a.mass, a.radius, kG}, 0.5, ax, ay, 2);
    const auto& s = tree.stats();
    EXPECT_LT(s.nodes, 2 * n);
    return static_cast<double>(s.cell_interactions + s.pair_interactions) / n;
  };
  const double small = terms_per_particle(2000);
  const double large = terms_per_particle(8000);
  EXPECT_LT(large, 1.5 * small);
  EXPECT_LT(large, 0.06 * 8000);
}

}  // namespace
