// test_aggregate.cpp — see test_aggregate.hpp.
#include "gravity/test_aggregate.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include "rubble/error.hpp"

namespace rubble {

namespace {

// 53-bit uniform in [0, 1) from one 64-bit draw: the same on every
// platform, unlike std::uniform_real_distribution.
double uniform01(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

// Cell list over the square [-h, h]^2 rebuilt by a counting sort, so the
// particles of a cell are listed in index order.
struct Grid {
  double h = 0, cell = 1;
  int nc = 1;
  std::vector<int> start, items;

  int coord(double v) const {
    const int c = static_cast<int>(std::floor((v + h) / cell));
    return std::clamp(c, 0, nc - 1);
  }
  void build(const std::vector<double>& x, const std::vector<double>& y) {
    const std::size_t n = x.size();
    start.assign(static_cast<std::size_t>(nc) * nc + 1, 0);
    items.resize(n);
    for (std::size_t i = 0; i < n; ++i) ++start[id(coord(x[i]), coord(y[i])) + 1];
    for (std::size_t c = 1; c < start.size(); ++c) start[c] += start[c - 1];
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < n; ++i) {
      items[static_cast<std::size_t>(fill[id(coord(x[i]), coord(y[i]))]++)] = static_cast<int>(i);
    }
  }
  std::size_t id(int cx, int cy) const {
    return static_cast<std::size_t>(cy) * static_cast<std::size_t>(nc) +
           static_cast<std::size_t>(cx);
  }
};

}  // namespace

TestAggregate make_test_aggregate(const TestAggregateDef& def) {
  if (def.n < 1)
    throw Error("make_test_aggregate: n = " + std::to_string(def.n) + ": must be >= 1");
  if (!(def.small_radius > 0) || !(def.large_radius >= def.small_radius)) {
    throw Error("make_test_aggregate: radii must satisfy 0 < small_radius <= large_radius");
  }
  if (!(def.filling > 0) || !(def.filling < 0.82)) {
    throw Error("make_test_aggregate: filling = " + std::to_string(def.filling) +
                ": must be in (0, 0.82) (random packings jam near 0.84)");
  }
  const auto n = static_cast<std::size_t>(def.n);
  TestAggregate a;
  a.radius.resize(n);
  a.mass.resize(n);
  double area = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = i % 2 == 0 ? def.large_radius : def.small_radius;
    a.radius[i] = r;
    a.mass[i] = def.density * 4.0 / 3.0 * std::numbers::pi * r * r * r;
    area += std::numbers::pi * r * r;
  }
  const double big = def.large_radius;
  // A single particle needs a disk at least its own size.
  a.disk_radius = std::max(std::sqrt(area / (def.filling * std::numbers::pi)), big);
  const double disk = a.disk_radius;

  // Centres uniform in the disk each particle fits in (rejection sampling).
  std::mt19937_64 rng(def.seed);
  a.x.resize(n);
  a.y.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double reach = disk - a.radius[i];
    double px, py;
    do {
      px = (2 * uniform01(rng) - 1) * reach;
      py = (2 * uniform01(rng) - 1) * reach;
    } while (px * px + py * py > reach * reach);
    a.x[i] = px;
    a.y[i] = py;
  }

  // The relaxation works on a copy ordered by grid cell (memory locality);
  // perm[k] is the particle stored at k. The order is fixed by the initial
  // positions, so the result is still a pure function of the definition.
  Grid grid;
  grid.cell = 2 * big * 1.05;
  grid.nc = std::max(1, static_cast<int>(std::ceil(2 * disk / grid.cell)));
  grid.h = 0.5 * grid.nc * grid.cell;
  grid.build(a.x, a.y);
  std::vector<int> perm = grid.items;
  std::vector<double> px(n), py(n), pr(n);
  for (std::size_t k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(perm[k]);
    px[k] = a.x[i];
    py[k] = a.y[i];
    pr[k] = a.radius[i];
  }
  // Calls fn(i, j) for every neighbour pair i < j (storage order) within
  // one cell of each other, cell by cell.
  auto for_each_pair = [&](auto&& fn) {
    grid.build(px, py);
    for (std::size_t t = 0; t < n; ++t) {
      const auto i = static_cast<std::size_t>(grid.items[t]);
      const int cx = grid.coord(px[i]), cy = grid.coord(py[i]);
      for (int oy = std::max(cy - 1, 0); oy <= std::min(cy + 1, grid.nc - 1); ++oy) {
        for (int ox = std::max(cx - 1, 0); ox <= std::min(cx + 1, grid.nc - 1); ++ox) {
          const std::size_t c = grid.id(ox, oy);
          for (int u = grid.start[c]; u < grid.start[c + 1]; ++u) {
            const auto j = static_cast<std::size_t>(grid.items[static_cast<std::size_t>(u)]);
            if (j > i) fn(i, j);
          }
        }
      }
    }
  };

  // Gauss-Seidel relaxation: each overlapping pair is pushed apart
  // symmetrically to slightly beyond contact (the slack speeds convergence
  // up; it only opens small gaps), then every particle is projected back
  // into the disk. Below jamming this ends with no overlap at all.
  constexpr double kSlack = 1e-2;  // relative extra separation per push
  constexpr int kMaxSweeps = 20000;
  for (a.iterations = 1; a.iterations <= kMaxSweeps; ++a.iterations) {
    bool any = false;
    for_each_pair([&](std::size_t i, std::size_t j) {
      const double dx = px[j] - px[i], dy = py[j] - py[i];
      const double s = pr[i] + pr[j];
      const double d2 = dx * dx + dy * dy;
      if (d2 >= s * s) return;
      any = true;
      const double d = std::sqrt(d2);
      // Coincident centres: separate along x, a fixed choice.
      const double ux = d > 0 ? dx / d : 1.0, uy = d > 0 ? dy / d : 0.0;
      const double push = 0.5 * (s * (1 + kSlack) - d);
      px[i] -= push * ux;
      py[i] -= push * uy;
      px[j] += push * ux;
      py[j] += push * uy;
    });
    if (!any) break;
    for (std::size_t k = 0; k < n; ++k) {
      const double reach = disk - pr[k];
      const double d = std::sqrt(px[k] * px[k] + py[k] * py[k]);
      if (d > reach) {
        px[k] *= reach / d;
        py[k] *= reach / d;
      }
    }
  }
  if (a.iterations > kMaxSweeps) {
    throw Error("make_test_aggregate: overlaps did not relax in " + std::to_string(kMaxSweeps) +
                " sweeps (filling " + std::to_string(def.filling) + ")");
  }

  // The largest overlap left (negative: the smallest gap), over all
  // neighbour pairs.
  a.max_overlap = -big;
  for_each_pair([&](std::size_t i, std::size_t j) {
    const double dx = px[j] - px[i], dy = py[j] - py[i];
    a.max_overlap = std::max(a.max_overlap, pr[i] + pr[j] - std::sqrt(dx * dx + dy * dy));
  });
  for (std::size_t k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(perm[k]);
    a.x[i] = px[k];
    a.y[i] = py[k];
  }
  return a;
}

}  // namespace rubble
