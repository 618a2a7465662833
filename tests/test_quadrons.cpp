// test_quadrons.cpp — contact network, cells and quadron areas on packings
// with known answers.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <vector>

#include "analysis_packings.hpp"
#include "rubble/analysis.hpp"
#include "rubble/error.hpp"

namespace {

using rubble::QuadronTessellation;
using rubble::test::Packing;

QuadronTessellation tessellate(const Packing& p) {
  QuadronTessellation t;
  rubble::compute_quadrons(p.x, p.y, p.r, p.contacts, t);
  return t;
}

// Rounding of sums of O(N) areas of size a^2: 1e-12 relative is ~1e4 ulp,
// far above the rounding of these few hundred terms and far below any
// geometric mistake (which would be O(1) relative).
constexpr double kRel = 1e-12;

TEST(Quadrons, HexagonalInteriorParticleArea) {
  const double r = 2.5, a = 2 * r;
  const Packing p = rubble::test::hex_parallelogram(8, 7, a, r);
  const QuadronTessellation t = tessellate(p);
  const double expected = 2 * std::sqrt(3.0) * r * r;
  int interior = 0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (t.coordination[k] == 6) {
      ++interior;
      EXPECT_NEAR(t.area[k], expected, kRel * expected) << "particle " << k;
      EXPECT_FALSE(t.boundary[k]);
    } else {
      EXPECT_TRUE(t.boundary[k]) << "particle " << k;
    }
  }
  EXPECT_EQ(interior, 6 * 5);
  EXPECT_EQ(t.components, 1);
  EXPECT_EQ(t.overlap_area, 0.0);
  EXPECT_EQ(t.nonconvex_area, 0.0);
  // Triangular cells: 2 per lattice rhombus.
  EXPECT_EQ(t.void_cells, 2 * 7 * 6);
  for (const rubble::Cell& c : t.cells) {
    if (!c.outer) {
      EXPECT_EQ(c.count, 3);
    }
  }
}

TEST(Quadrons, HexagonalBoundaryPolygonArea) {
  // The boundary polygon joins the midpoints of consecutive boundary
  // centres: the centres' parallelogram minus a quarter of the triangle at
  // each of the 4 corners (sides a, a, angle 60 or 120 degrees).
  const double r = 0.7, a = 2 * r;
  const int L = 9, M = 6;
  const Packing p = rubble::test::hex_parallelogram(L, M, a, r);
  const QuadronTessellation t = tessellate(p);
  const double expected =
      (L - 1) * (M - 1) * a * a * std::sqrt(3.0) / 2 - std::sqrt(3.0) / 4 * a * a;
  EXPECT_NEAR(t.boundary_area, expected, kRel * expected);
  EXPECT_NEAR(t.total_area, expected, kRel * expected);
  EXPECT_LT(t.tessellation_rel_error(), 1e-12);
}

TEST(Quadrons, SquarePacking) {
  const double r = 1.5, a = 2 * r;
  const int L = 7, M = 5;
  const Packing p = rubble::test::square_grid(L, M, a, r);
  const QuadronTessellation t = tessellate(p);
  int interior = 0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (t.coordination[k] == 4) {
      ++interior;
      EXPECT_NEAR(t.area[k], 4 * r * r, kRel * 4 * r * r) << "particle " << k;
    }
  }
  EXPECT_EQ(interior, (L - 2) * (M - 2));
  EXPECT_EQ(t.void_cells, (L - 1) * (M - 1));
  for (const rubble::Cell& c : t.cells) {
    if (c.outer) continue;
    EXPECT_EQ(c.count, 4);
    // Voids are traversed clockwise: negative signed area (2 r^2 each).
    EXPECT_NEAR(c.signed_area, -2 * r * r, kRel * r * r);
  }
  const double boundary = (L - 1) * (M - 1) * a * a - a * a / 2;
  EXPECT_NEAR(t.total_area, boundary, kRel * boundary);
}

TEST(Quadrons, SingleVoidInHexagonalPacking) {
  // Removing the centre of a 3-ring hexagon leaves one hexagonal void whose
  // nodes are the 6 contacts between ring particles, at a*sqrt(3)/2 from the
  // centre: area 9 sqrt(3) a^2 / 8. The total area does not change, the
  // particles not touching the void keep (sqrt 3 / 2) a^2, so by symmetry each
  // of the 6 ring particles gains a sixth of the lost one: 7 sqrt(3) a^2 / 12.
  const double r = 1.0, a = 2 * r;
  const Packing full = rubble::test::hex_hexagon(3, a, r, false);
  const Packing holed = rubble::test::hex_hexagon(3, a, r, true);
  const QuadronTessellation tf = tessellate(full);
  const QuadronTessellation th = tessellate(holed);
  EXPECT_NEAR(th.total_area, tf.total_area, kRel * tf.total_area);

  int hexagons = 0;
  for (const rubble::Cell& c : th.cells) {
    if (c.outer || c.count != 6) continue;
    ++hexagons;
    EXPECT_NEAR(c.signed_area, -9 * std::sqrt(3.0) * a * a / 8, kRel * a * a);
    EXPECT_NEAR(c.cx, 0.0, kRel * a);
    EXPECT_NEAR(c.cy, 0.0, kRel * a);
  }
  EXPECT_EQ(hexagons, 1);

  int ring = 0;
  for (std::size_t k = 0; k < holed.size(); ++k) {
    const double d = std::hypot(holed.x[k], holed.y[k]);
    if (std::abs(d - a) < 1e-9 * a) {
      ++ring;
      EXPECT_NEAR(th.area[k], 7 * std::sqrt(3.0) * a * a / 12, kRel * a * a) << "particle " << k;
    } else if (th.coordination[k] == 6) {
      EXPECT_NEAR(th.area[k], std::sqrt(3.0) / 2 * a * a, kRel * a * a) << "particle " << k;
    }
  }
  EXPECT_EQ(ring, 6);
}

TEST(Quadrons, RattlerInVoidOwnsNoArea) {
  // A small particle in the vacancy touching one ring particle is a rattler:
  // no area, no change to anyone else's area.
  const double r = 1.0, a = 2 * r;
  const Packing holed = rubble::test::hex_hexagon(3, a, r, true);
  Packing with = holed;
  const int ring = [&] {
    for (std::size_t k = 0; k < with.size(); ++k) {
      if (std::abs(with.x[k] - a) < 1e-9 && std::abs(with.y[k]) < 1e-9) return static_cast<int>(k);
    }
    return -1;
  }();
  ASSERT_GE(ring, 0);
  const int rattler = with.add(0.3, 0.0, 0.75);  // touches the ring particle at (a, 0)
  with.link(ring, rattler, 1.0);
  const QuadronTessellation t0 = tessellate(holed);
  const QuadronTessellation t1 = tessellate(with);
  EXPECT_TRUE(t1.rattler[rattler]);
  EXPECT_EQ(t1.area[rattler], 0.0);
  EXPECT_TRUE(std::isnan(t1.centroid_x[rattler]));
  EXPECT_FALSE(t1.network_contact.back());
  for (std::size_t k = 0; k < holed.size(); ++k) EXPECT_EQ(t1.area[k], t0.area[k]) << k;
  EXPECT_EQ(t1.coordination[ring], t0.coordination[ring] + 1);
}

TEST(Quadrons, DanglingChainsArePeeled) {
  // A triangle with a 3-particle tail: the tail end has 1 contact, and
  // after it is removed its neighbour has 1, and so on.
  Packing p;
  p.add(0, 0, 1);
  p.add(2, 0, 1);
  p.add(1, std::sqrt(3.0), 1);
  p.add(4, 0, 1);
  p.add(6, 0, 1);
  p.add(8, 0, 1);
  p.link_touching(1.0, 1e-9);
  ASSERT_EQ(p.contacts.size(), 6u);
  const QuadronTessellation t = tessellate(p);
  for (int k = 0; k < 3; ++k) EXPECT_FALSE(t.rattler[k]);
  for (int k = 3; k < 6; ++k) EXPECT_TRUE(t.rattler[k]);
  // The triangle alone: one void (the triangle of its 3 contact points, area
  // sqrt(3)/4) and the boundary through the same three points.
  EXPECT_EQ(t.void_cells, 1);
  EXPECT_NEAR(t.total_area, std::sqrt(3.0) / 4, 1e-14);
  EXPECT_NEAR(t.boundary_area, std::sqrt(3.0) / 4, 1e-14);
}

TEST(Quadrons, QuadronAreaSignAndFactor) {
  // One quadron by hand: a square of 4 equal particles (side 2, contact
  // points at edge midpoints). Particle 0 at the origin has contacts (1, 0)
  // and (0, 1); its void edge runs (1, 0) -> (0, 1), P = (0.5, 0.5), C =
  // (1, 1): the quadron is the triangle pair of area 1/2 |r x R| = 1/2.
  Packing p;
  p.add(0, 0, 1);
  p.add(2, 0, 1);
  p.add(2, 2, 1);
  p.add(0, 2, 1);
  p.link(0, 1);
  p.link(1, 2);
  p.link(2, 3);
  p.link(0, 3);
  const QuadronTessellation t = tessellate(p);
  bool found = false;
  for (const rubble::Quadron& q : t.quadrons) {
    if (q.particle != 0 || q.outer) continue;
    found = true;
    EXPECT_DOUBLE_EQ(q.ax, 1.0);
    EXPECT_DOUBLE_EQ(q.ay, 0.0);
    EXPECT_DOUBLE_EQ(q.bx, 0.0);
    EXPECT_DOUBLE_EQ(q.by, 1.0);
    EXPECT_DOUBLE_EQ(q.area, 0.5);
    EXPECT_TRUE(q.convex);
    EXPECT_FALSE(q.overlapping);
  }
  EXPECT_TRUE(found);
  // The closing quadron of its outer edge (0, 1) -> (1, 0) is the triangle
  // (P, a, b) with P on the chord: area 0; all area is the void (2).
  EXPECT_DOUBLE_EQ(t.total_area, 2.0);
  EXPECT_DOUBLE_EQ(t.area[0], 0.5);
}

// Reference area of the region enclosed by the boundary, built without the
// face traversal: the void cells plus every network particle's polygon of
// contact points (sorted by atan2 here) tile it.
double reference_area(const Packing& p, const QuadronTessellation& t) {
  double sum = 0;
  for (const rubble::Cell& c : t.cells) {
    if (!c.outer) sum -= c.signed_area;
  }
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (t.rattler[k]) continue;
    std::vector<std::pair<double, std::pair<double, double>>> pts;
    for (std::size_t c = 0; c < p.contacts.size(); ++c) {
      if (!t.network_contact[c]) continue;
      const rubble::Contact& ct = p.contacts[c];
      if (ct.i != static_cast<int>(k) && ct.j != static_cast<int>(k)) continue;
      const double reach = p.r[ct.i] - 0.5 * ct.overlap;
      const double cx = p.x[ct.i] + reach * ct.nx, cy = p.y[ct.i] + reach * ct.ny;
      pts.push_back({std::atan2(cy - p.y[k], cx - p.x[k]), {cx, cy}});
    }
    std::sort(pts.begin(), pts.end());
    double twice = 0;
    for (std::size_t m = 0; m < pts.size(); ++m) {
      const auto& u = pts[m].second;
      const auto& v = pts[(m + 1) % pts.size()].second;
      twice += (u.first - p.x[k]) * (v.second - p.y[k]) - (u.second - p.y[k]) * (v.first - p.x[k]);
    }
    sum += 0.5 * twice;
  }
  return sum;
}

TEST(Quadrons, DisorderedPackingTessellatesBoundaryPolygon) {
  for (std::uint64_t seed : {1u, 2u, 3u, 4u}) {
    const Packing p = rubble::test::disordered(24, 20, 1.0, seed, 0.12);
    const QuadronTessellation t = tessellate(p);
    ASSERT_GT(t.boundary_area, 0.0);
    // The criterion: sum A_q equals the boundary polygon area to 1e-9.
    EXPECT_LT(t.tessellation_rel_error(), 1e-9) << "seed " << seed;
    EXPECT_NEAR(t.boundary_area, reference_area(p, t), 1e-9 * t.boundary_area) << "seed " << seed;
    EXPECT_EQ(t.inverted_cells, 0);
    int rattlers = 0;
    for (auto f : t.rattler) rattlers += f;
    EXPECT_GT(rattlers, 0) << "seed " << seed << ": the packing should hold rattlers";
    // This lattice with 12% vacancies has far more tortuous voids than a
    // gravity-formed aggregate (paper: < 0.22% overlapping); still only a
    // few percent of the area (0.1% to 4% for seeds 1..4) overlaps.
    EXPECT_GT(t.overlap_fraction(), 0.0) << "seed " << seed;
    EXPECT_LT(t.overlap_fraction(), 0.05) << "seed " << seed;
    EXPECT_LE(t.overlap_area, t.nonconvex_area) << "seed " << seed;
  }
}

TEST(Quadrons, NonConvexCellHasOverlappingQuadrons) {
  // A ring of equal particles along a C-shaped band (between radii 8 and 10,
  // from -150 to 150 degrees): the cell centroid lies in the C's opening,
  // outside the cell, so quadrons on the inner arc come out negative.
  Packing p;
  const int per_arc = 24;
  const double span = 5 * std::numbers::pi / 6;
  for (int k = 0; k <= per_arc; ++k) {
    const double th = -span + 2 * span * k / per_arc;
    p.add(10 * std::cos(th), 10 * std::sin(th), 0.3);
  }
  for (int k = per_arc; k >= 0; --k) {
    const double th = -span + 2 * span * k / per_arc;
    p.add(8 * std::cos(th), 8 * std::sin(th), 0.3);
  }
  const int n = static_cast<int>(p.size());
  for (int k = 0; k < n; ++k) p.link(k, (k + 1) % n);
  const QuadronTessellation t = tessellate(p);
  ASSERT_EQ(t.void_cells, 1);
  const rubble::Cell* cell = nullptr;
  for (const rubble::Cell& c : t.cells) {
    if (!c.outer) cell = &c;
  }
  ASSERT_NE(cell, nullptr);
  EXPECT_GT(std::hypot(cell->cx, cell->cy), 0.0);
  EXPECT_LT(std::hypot(cell->cx, cell->cy), 8.0);  // in the opening
  int negative = 0;
  for (const rubble::Quadron& q : t.quadrons) {
    if (!q.outer && q.area < 0) {
      ++negative;
      EXPECT_TRUE(q.overlapping);
      EXPECT_FALSE(q.convex);
    }
  }
  EXPECT_GT(negative, 0);
  EXPECT_GT(t.overlap_fraction(), 0.0);
  // Signed areas still tessellate exactly.
  EXPECT_LT(t.tessellation_rel_error(), 1e-12);
  EXPECT_NEAR(t.total_area, -cell->signed_area, 1e-12 * t.total_area);
}

TEST(Quadrons, TwoComponents) {
  Packing p = rubble::test::hex_parallelogram(4, 4, 2.0, 1.0);
  const QuadronTessellation one = tessellate(p);
  Packing two = p;
  for (std::size_t k = 0; k < p.size(); ++k) two.add(p.x[k] + 100, p.y[k], p.r[k]);
  two.link_touching(0, 1e-9);
  const QuadronTessellation t = tessellate(two);
  EXPECT_EQ(t.components, 2);
  EXPECT_NEAR(t.boundary_area, 2 * one.boundary_area, 1e-12 * t.boundary_area);
  EXPECT_LT(t.tessellation_rel_error(), 1e-12);
}

TEST(Quadrons, DeterministicAndOrderIndependentAreas) {
  const Packing p = rubble::test::disordered(16, 16, 1.0, 7, 0.1);
  const QuadronTessellation a = tessellate(p);
  const QuadronTessellation b = tessellate(p);
  ASSERT_EQ(a.area.size(), b.area.size());
  EXPECT_EQ(std::memcmp(a.area.data(), b.area.data(), a.area.size() * sizeof(double)), 0);
  // Reversing the contact list changes no area beyond rounding.
  Packing r = p;
  std::reverse(r.contacts.begin(), r.contacts.end());
  const QuadronTessellation c = tessellate(r);
  for (std::size_t k = 0; k < p.size(); ++k) EXPECT_NEAR(c.area[k], a.area[k], 1e-12) << k;
}

TEST(Quadrons, RejectsBadContacts) {
  Packing p = rubble::test::hex_parallelogram(3, 3, 2.0, 1.0);
  QuadronTessellation t;
  auto bad = p.contacts;
  std::swap(bad[0].i, bad[0].j);
  EXPECT_THROW(rubble::compute_quadrons(p.x, p.y, p.r, bad, t), rubble::Error);
  bad = p.contacts;
  bad[1].j = 1000;
  EXPECT_THROW(rubble::compute_quadrons(p.x, p.y, p.r, bad, t), rubble::Error);
  bad = p.contacts;
  bad.push_back(bad[2]);
  EXPECT_THROW(rubble::compute_quadrons(p.x, p.y, p.r, bad, t), rubble::Error);
  bad = p.contacts;
  bad[0].nx = std::nan("");
  EXPECT_THROW(rubble::compute_quadrons(p.x, p.y, p.r, bad, t), rubble::Error);
}

TEST(Quadrons, EmptyAndTinyInputs) {
  Packing p;
  QuadronTessellation t;
  rubble::compute_quadrons(p.x, p.y, p.r, p.contacts, t);
  EXPECT_EQ(t.total_area, 0.0);
  EXPECT_EQ(t.tessellation_rel_error(), 0.0);
  p.add(0, 0, 1);
  p.add(2, 0, 1);
  p.link(0, 1);
  rubble::compute_quadrons(p.x, p.y, p.r, p.contacts, t);
  EXPECT_TRUE(t.rattler[0]);
  EXPECT_TRUE(t.rattler[1]);
  EXPECT_EQ(t.quadrons.size(), 0u);
}

}  // namespace
