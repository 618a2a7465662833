// gravity_tree_walk.cpp — stage 5 of the Barnes-Hut tree (see
// gravity_tree_impl.hpp): one walk per group of targets builds its
// interaction lists, then SIMD kernels sum the far field (multipole terms
// of accepted cells) and the near field (exact pairs of opened leaves).
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>

#include "gravity/gravity_tree_impl.hpp"
#include "gravity/pair_kernel.hpp"

namespace rubble {

using namespace barnes_hut;  // NOLINT: the tree's own types, in its own files

namespace {

// The far field: one accepted cell's terms at one target, in single
// precision and the call's units. With z the offset from the cell's centre
// of mass to the target, r = |z|, i = 1/r and u = z i (a unit vector), the
// gradient of each Legendre term
//   grad[Re(conj(A) z^k) r^-p] = k A conj(z)^(k-1) r^-p - p Re(conj(A) z^k) r^-(p+2) z
// (p = n + k + 1), collected by powers of i, gives
//   a = i^2 [ -M u + i^2 (T2 + i (T3 + i T4)) ],
//   T2 = 3/2 A22 conj(u) - (3/4 T + 15/4 G22) u,
//   T3 = 3/8 A31 + 15/8 A33 conj(u)^2 - (15/8 G31 + 35/8 G33) u,
//   T4 = 5/8 A42 conj(u) + 35/16 A44 conj(u)^3 - (45/64 A40 + 35/16 G42 + 315/64 G44) u,
//   G_nk = Re(conj(A_nk) u^k).
// Each bracket holds a moment of degree d times i^d, ~ M (l / r)^d <= M
// theta^d: nothing in the evaluation is larger than the result M / r^2, so
// float's range cannot overflow for any geometry (tiny high moments may
// flush to zero, where they are negligible). Order 2 is the classic
// monopole + quadrupole.
// a * b + c for the float fields, fused (one rounding) in builds for a CPU
// with FMA (chosen at compile time: __FMA__ on x86-64, e.g. -march=native
// on any x86-64 CPU since 2013; __ARM_FEATURE_FMA on ARM). -ffp-contract=off
// (CMakeLists.txt) keeps the compiler from fusing anything itself, and
// std::fma is exactly specified, so such builds give the same bits on any
// CPU and for any thread count; a build without FMA (RUBBLE_NATIVE=OFF on
// x86-64) rounds twice: as accurate, other bits. Measured: a tree call ~3%
// faster (N = 3000, one thread).
inline float fmadd(float a, float b, float c) {
#if defined(__FMA__) || defined(__ARM_FEATURE_FMA)
  return std::fma(a, b, c);
#else
  return a * b + c;
#endif
}

// Always inlined: it is the body of accumulate_cells' SIMD loop, and a call
// there leaves the loop scalar (2.4x slower). GCC stopped inlining it in one
// variant of evaluate() tried (hot_loops_vectorise caught it).
template <int Order>
[[gnu::always_inline]] inline void cell_term(const float* f, float ux, float uy, float ri,
                                             float& ax, float& ay) {
  // The record holds 3/2 A22, 15/8 A31, 15/8 A33 and 35/16 A44
  // (kTermScale): the brackets below are the formulas above with those
  // factors taken out (4.375 = 7/3 x 15/8, 4.921875 = 9/4 x 35/16).
  const float u2x = fmadd(ux, ux, -uy * uy), u2y = (ux + ux) * uy;
  const float r20 = f[4], i20 = f[5];
  // Degree 2: A22 = mu_20 (x 3/2), T.
  const float g22 = fmadd(r20, u2x, i20 * u2y);
  const float c2 = fmadd(2.5f, g22, 0.75f * f[3]);
  float bx = fmadd(-c2, ux, fmadd(r20, ux, i20 * uy));
  float by = fmadd(-c2, uy, fmadd(i20, ux, -r20 * uy));
  if constexpr (Order >= 3) {
    // Degree 3: A31 = mu_21, A33 = mu_30 (both x 15/8).
    const float r21 = f[6], i21 = f[7], r30 = f[8], i30 = f[9];
    const float u3x = fmadd(u2x, ux, -u2y * uy), u3y = fmadd(u2x, uy, u2y * ux);
    const float g31 = fmadd(r21, ux, i21 * uy);
    const float g33 = fmadd(r30, u3x, i30 * u3y);
    const float c3 = fmadd(7.0f / 3.0f, g33, g31);
    float dx = fmadd(-c3, ux, fmadd(0.2f, r21, fmadd(r30, u2x, i30 * u2y)));
    float dy = fmadd(-c3, uy, fmadd(0.2f, i21, fmadd(i30, u2x, -r30 * u2y)));
    if constexpr (Order >= 4) {
      // Degree 4: A40 = mu_22, A42 = mu_31, A44 = mu_40 (x 35/16).
      const float m22 = f[10], r31 = f[11], i31 = f[12], r40 = f[13], i40 = f[14];
      const float u4x = fmadd(u3x, ux, -u3y * uy), u4y = fmadd(u3x, uy, u3y * ux);
      const float g42 = fmadd(r31, u2x, i31 * u2y);
      const float g44 = fmadd(r40, u4x, i40 * u4y);
      const float c4 = fmadd(2.25f, g44, fmadd(2.1875f, g42, 0.703125f * m22));
      const float ex =
          fmadd(-c4, ux, fmadd(0.625f, fmadd(r31, ux, i31 * uy), fmadd(r40, u3x, i40 * u3y)));
      const float ey =
          fmadd(-c4, uy, fmadd(0.625f, fmadd(i31, ux, -r31 * uy), fmadd(i40, u3x, -r40 * u3y)));
      dx = fmadd(ri, ex, dx);
      dy = fmadd(ri, ey, dy);
    }
    bx = fmadd(ri, dx, bx);
    by = fmadd(ri, dy, by);
  }
  const float i2 = ri * ri;
  ax = fmadd(i2, fmadd(i2, bx, -f[2] * ux), ax);
  ay = fmadd(i2, fmadd(i2, by, -f[2] * uy), ay);
}

// Acceleration of the accepted cells at kChunk targets (offsets tx, ty from
// the group origin, scaled), cells given by their records and scaled
// offsets (czx, czy) from the same origin, added in list order, one sum per
// target: float within blocks of kCellBlock cells, double across blocks.
//
// Each block runs in two loops. The first finds the unit vectors u and the
// inverse distances of the block's cell-target pairs into the scratch (in
// L1); the second evaluates the terms from them. In one loop, every term
// was a chain of ~90 cycles (subtraction, square root, division, the powers
// of u, the brackets) too long for the out-of-order window to overlap the
// next cell's: the loop ran at half the rate of its multiplies. The
// operations are the same, so are the results.
template <int Order>
void accumulate_cells(const float* tx, const float* ty, const float* rec, Scratch& s, std::size_t n,
                      double (&ax)[kChunk], double (&ay)[kChunk]) {
  double dx_sum[kChunk], dy_sum[kChunk];
  for (std::size_t k = 0; k < kChunk; ++k) dx_sum[k] = dy_sum[k] = 0;
  const std::uint32_t* cells = s.cells.data();
  float* __restrict bux = s.bux.data();
  float* __restrict buy = s.buy.data();
  float* __restrict bri = s.bri.data();
  for (std::size_t c0 = 0; c0 < n; c0 += kCellBlock) {
    const std::size_t c1 = std::min(n, c0 + kCellBlock);
    for (std::size_t c = c0; c < c1; ++c) {
      const float cx = s.czx[c], cy = s.czy[c];
      float* __restrict ux = bux + (c - c0) * kChunk;
      float* __restrict uy = buy + (c - c0) * kChunk;
      float* __restrict ri = bri + (c - c0) * kChunk;
#pragma omp simd
      for (std::size_t k = 0; k < kChunk; ++k) {
        const float zx = tx[k] - cx, zy = ty[k] - cy;
        const float i = 1.0f / std::sqrt(zx * zx + zy * zy);
        ux[k] = zx * i;
        uy[k] = zy * i;
        ri[k] = i;
      }
    }
    float sx[kChunk], sy[kChunk];
    for (std::size_t k = 0; k < kChunk; ++k) sx[k] = sy[k] = 0;
    for (std::size_t c = c0; c < c1; ++c) {
      const float* f = rec + kRecord * cells[c];
      const float* __restrict ux = bux + (c - c0) * kChunk;
      const float* __restrict uy = buy + (c - c0) * kChunk;
      const float* __restrict ri = bri + (c - c0) * kChunk;
#pragma omp simd
      for (std::size_t k = 0; k < kChunk; ++k) {
        cell_term<Order>(f, ux[k], uy[k], ri[k], sx[k], sy[k]);
      }
    }
    for (std::size_t k = 0; k < kChunk; ++k) {
      dx_sum[k] += sx[k];
      dy_sum[k] += sy[k];
    }
  }
  for (std::size_t k = 0; k < kChunk; ++k) {
    ax[k] = dx_sum[k];
    ay[k] = dy_sum[k];
  }
}

// The near field: the particles of a group's opened leaves, in single
// precision. The exact pair law costs a square root and a division per pair
// and term, and those are twice as fast per lane in float as in double (8
// lanes per AVX2 register instead of 4): this loop was 44% of a call. The
// precision is more than the tree's: positions are taken relative to the
// group's first particle in double and then rounded, so a pair's offset
// carries a relative error ~1e-7 whatever the aggregate's size, and the sums
// (~360 terms at theta = 0.5) stay near 1e-6 of the near field, against a
// tree error of ~2e-5 (median) relative to direct summation (measured in
// tests/test_gravity_tree.cpp). c = q^3 must stay inside float's range:
// distances and radii between 1e-12 and 1e12 (in any unit).
//
// near_sources() writes the ranges' particles (offsets from (ox, oy), mass,
// radius) into the scratch once per group; accumulate_near() then sums them
// at kChunk targets in list order, one sum per target.
std::size_t near_sources(const double* x, const double* y, const float* m, const float* r,
                         const std::uint32_t* ranges, std::size_t n_ranges, double ox, double oy,
                         Scratch& s) {
  std::size_t c = 0;
  float* __restrict nx = s.nx.data();
  float* __restrict ny = s.ny.data();
  float* __restrict nm = s.nm.data();
  float* __restrict nr = s.nr.data();
  for (std::size_t q = 0; q < n_ranges; ++q) {
    const std::size_t b = ranges[2 * q], len = ranges[2 * q + 1] - b;
#pragma omp simd
    for (std::size_t t = 0; t < len; ++t) {
      nx[c + t] = static_cast<float>(x[b + t] - ox);
      ny[c + t] = static_cast<float>(y[b + t] - oy);
      nm[c + t] = m[b + t];
      nr[c + t] = r[b + t];
    }
    c += len;
  }
  return c;
}

// Targets at offsets (tx, ty) from the same origin, radii tr. A source at a
// target's own position (the target itself) contributes exactly zero. The
// sums are float over blocks of kNearBlock sources and double across blocks:
// a float sum of n same-sign terms can lose ~n ulps (a particle far from
// the aggregate, whose group holds aggregate particles, sums all N of them),
// a block at most kNearBlock.
constexpr std::size_t kNearBlock = 32;
void accumulate_near(const float* tx, const float* ty, const float* tr, const Scratch& s,
                     std::size_t n, double (&ax)[kChunk], double (&ay)[kChunk]) {
  double dx_sum[kChunk], dy_sum[kChunk];
  for (std::size_t k = 0; k < kChunk; ++k) dx_sum[k] = dy_sum[k] = 0;
  const float *x = s.nx.data(), *y = s.ny.data(), *m = s.nm.data(), *r = s.nr.data();
  for (std::size_t j0 = 0; j0 < n; j0 += kNearBlock) {
    const std::size_t j1 = std::min(n, j0 + kNearBlock);
    float sx[kChunk], sy[kChunk];
    for (std::size_t k = 0; k < kChunk; ++k) sx[k] = sy[k] = 0;
    for (std::size_t j = j0; j < j1; ++j) {
      const float xj = x[j], yj = y[j], mj = m[j], rj = r[j];
#pragma omp simd
      for (std::size_t k = 0; k < kChunk; ++k) {
        const float dx = xj - tx[k], dy = yj - ty[k];
        const float f = mj / gravity_detail::pair_cube(dx, dy, tr[k] + rj);
        sx[k] = fmadd(f, dx, sx[k]);
        sy[k] = fmadd(f, dy, sy[k]);
      }
    }
    for (std::size_t k = 0; k < kChunk; ++k) {
      dx_sum[k] += sx[k];
      dy_sum[k] += sy[k];
    }
  }
  for (std::size_t k = 0; k < kChunk; ++k) {
    ax[k] = dx_sum[k];
    ay[k] = dy_sum[k];
  }
}

}  // namespace

// Stage 5a: the interaction lists of one group (the sorted particles
// [begin, end)): node ids of accepted cells, and index ranges of the
// particles of opened leaves, in walk order. A cell is accepted
// when the distance d from its centre of mass to the group's box exceeds
// both its opening distance (so the criterion holds for every particle of
// the group) and its reach plus the group's largest radius (so no accepted
// sphere can overlap a target, and a cell never accepts a group inside
// it). Everything else is opened; opened leaves contribute their particles
// with the exact pair law. Children are visited in Morton order.
void GravityTree::Impl::walk(std::uint32_t begin, std::uint32_t end, Scratch& s,
                             std::size_t& n_ranges, std::size_t& n_cells,
                             std::size_t& n_particles) const {
  // The group's box of centres and largest radius.
  double gx0 = sx[begin], gx1 = sx[begin], gy0 = sy[begin], gy1 = sy[begin], grmax = 0;
  for (std::uint32_t k = begin; k < end; ++k) {
    gx0 = std::min(gx0, sx[k]);
    gx1 = std::max(gx1, sx[k]);
    gy0 = std::min(gy0, sy[k]);
    gy1 = std::max(gy1, sy[k]);
    grmax = std::max(grmax, sr[k]);
  }
  std::uint32_t* cells = s.cells.data();
  std::uint32_t* ranges = s.ranges.data();
  std::uint32_t stack[kStackSize];
  int top = 0;
  stack[top++] = 0;
  n_ranges = 0;
  n_cells = 0;
  n_particles = 0;
  while (top > 0) {
    const std::uint32_t id = stack[--top];
    const NodeHot& c = hot[id];
    const double dx = std::max({gx0 - c.cx, 0.0, c.cx - gx1});
    const double dy = std::max({gy0 - c.cy, 0.0, c.cy - gy1});
    const double d2 = dx * dx + dy * dy;
    const double need = std::max(c.open, c.reach + grmax);
    if (d2 > need * need) {
      cells[n_cells++] = id;
    } else if (c.n_children == 0) {
      // Leaves adjacent in Morton order are adjacent in the sorted arrays:
      // one range.
      n_particles += c.end - c.begin;
      if (n_ranges > 0 && ranges[2 * n_ranges - 1] == c.begin) {
        ranges[2 * n_ranges - 1] = c.end;
      } else {
        ranges[2 * n_ranges] = c.begin;
        ranges[2 * n_ranges + 1] = c.end;
        ++n_ranges;
      }
    } else {
      // Reverse push: children pop in Morton order.
      for (std::uint32_t k = c.n_children; k-- > 0;) stack[top++] = c.first_child + k;
    }
  }
}

// Stage 5b: every group's lists, then its members' sums, kChunk members
// at a time.
// Called by every thread of the team (an orphaned worksharing loop).
template <int Order>
void GravityTree::Impl::evaluate(double g, std::span<double> ax, std::span<double> ay,
                                 GravitySlice slice) {
  // Slice members interleave (gi % count in [begin, end)): every slice
  // mixes centre and edge groups, so slices of equal width cost about the
  // same. Selected groups are numbered m = 0, 1, ... (width per cycle).
  const long all_groups = static_cast<long>((particles + kGroup - 1) / kGroup);
  const long width = slice.end - slice.begin;
  const long groups = (all_groups + slice.count - 1) / slice.count * width;
  Scratch& s = scratch[static_cast<std::size_t>(omp_get_thread_num())];
  const double far_unit = mass_unit * inv_lambda * inv_lambda;
  {
    // Any schedule gives the same results (each group is self-contained).
    // Guided balances groups of different cost with fewer grabs of the
    // shared counter than dynamic, 4 (each moves its cache line between the
    // cores): bench/ab/compare, two threads, 0.983 per tree call, 0.980 per
    // full step.
#pragma omp for schedule(guided) nowait
    for (long m = 0; m < groups; ++m) {
      const long gi = m / width * slice.count + slice.begin + m % width;
      if (gi >= all_groups) continue;
      const auto begin = static_cast<std::uint32_t>(gi) * kGroup;
      const std::uint32_t end = std::min(particles, begin + kGroup);
      std::size_t n_ranges = 0, n_cells = 0, n_particles = 0;
      walk(begin, end, s, n_ranges, n_cells, n_particles);
      const double ox = sx[begin], oy = sy[begin];
      const std::size_t n_near = near_sources(sx.data(), sy.data(), smf.data(), srf.data(),
                                              s.ranges.data(), n_ranges, ox, oy, s);
      for (std::size_t c = 0; c < n_cells; ++c) {
        const NodeHot& h = hot[s.cells[c]];
        s.czx[c] = static_cast<float>((h.cx - ox) * inv_lambda);
        s.czy[c] = static_cast<float>((h.cy - oy) * inv_lambda);
      }
      for (std::uint32_t k0 = begin; k0 < end; k0 += kChunk) {
        double cx[kChunk], cy[kChunk], px[kChunk], py[kChunk];
        float tx[kChunk], ty[kChunk];
        for (std::size_t k = 0; k < kChunk; ++k) {
          tx[k] = static_cast<float>((sx[k0 + k] - ox) * inv_lambda);
          ty[k] = static_cast<float>((sy[k0 + k] - oy) * inv_lambda);
        }
        accumulate_cells<Order>(tx, ty, rec.data(), s, n_cells, cx, cy);
        for (std::size_t k = 0; k < kChunk; ++k) {
          tx[k] = static_cast<float>(sx[k0 + k] - ox);
          ty[k] = static_cast<float>(sy[k0 + k] - oy);
        }
        accumulate_near(tx, ty, &srf[k0], s, n_near, px, py);
        const std::uint32_t members = std::min<std::uint32_t>(kChunk, end - k0);
        for (std::uint32_t k = 0; k < members; ++k) {
          const std::uint32_t i = order[k0 + k];
          ax[i] = g * (far_unit * cx[k] + px[k]);
          ay[i] = g * (far_unit * cy[k] + py[k]);
        }
      }
      const auto members = static_cast<std::int64_t>(end - begin);
      s.cell_terms += members * static_cast<std::int64_t>(n_cells);
      s.pair_terms += members * static_cast<std::int64_t>(n_particles);
    }
  }
}

// The expansion orders accelerations() dispatches to.
template void GravityTree::Impl::evaluate<2>(double, std::span<double>, std::span<double>,
                                             GravitySlice);
template void GravityTree::Impl::evaluate<3>(double, std::span<double>, std::span<double>,
                                             GravitySlice);
template void GravityTree::Impl::evaluate<4>(double, std::span<double>, std::span<double>,
                                             GravitySlice);

}  // namespace rubble
