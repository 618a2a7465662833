// pair_kernel.hpp — the pair law of rubble/gravity.hpp as vectorisable loops
// (engine-internal, shared by direct summation and the tree's near field).
//
// Every sum here runs over its sources in index order, split into kLanes
// fixed partial sums (source j goes to lane j % kLanes) that are combined in
// one fixed order. The lanes let the compiler vectorise the loop without
// reassociating floating-point sums (no -ffast-math), and the result depends
// only on the inputs, never on the thread that computes it.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace rubble::gravity_detail {

// 8 doubles = one AVX-512 register or two AVX2 registers.
inline constexpr std::size_t kLanes = 8;

// Fixed-order combination of the lane partial sums (a balanced tree).
inline double combine_lanes(const double (&v)[kLanes]) {
  return ((v[0] + v[1]) + (v[2] + v[3])) + ((v[4] + v[5]) + (v[6] + v[7]));
}

// The pair law's denominator for the separation (dx, dy): r^3 outside
// contact (r >= s = ri + rj), s^3 inside, written as q^3 with q^2 =
// max(r^2, s^2) so that there is no branch to if-convert: with the two
// branches written out (r2 * sqrt(r2) or s2 * s), GCC 12 sinks the sqrt into
// one of them and leaves the loops scalar on AVX2 (AVX-512 masks hid this).
// The value is bitwise the same: in binary floating point with rounding to
// nearest, sqrt(fl(s * s)) == s exactly.
// (Also in float, for the tree's single-precision near field.)
template <class Real>
inline Real pair_cube(Real dx, Real dy, Real s) {
  const Real r2 = dx * dx + dy * dy;
  const Real q2 = std::max(r2, s * s);
  return q2 * std::sqrt(q2);
}

// Acceleration / G of a target at (xi, yi) with radius ri from the sources
// j = 0..n-1 (positions x, y, masses m, radii r), accumulated into (sx, sy);
// the caller multiplies by G once: a = G sum_j m_j d_j / pair_cube(d_j).
// A source at the target's own position contributes exactly zero (d = 0
// with a finite factor): that is how the self pair is skipped, branch-free.
inline void accumulate_pairs(double xi, double yi, double ri, const double* x, const double* y,
                             const double* m, const double* r, std::size_t n, double& sx,
                             double& sy) {
  double ax[kLanes] = {}, ay[kLanes] = {};
  std::size_t j = 0;
  for (; j + kLanes <= n; j += kLanes) {
#pragma omp simd
    for (std::size_t k = 0; k < kLanes; ++k) {
      const double dx = x[j + k] - xi, dy = y[j + k] - yi;
      const double f = m[j + k] / pair_cube(dx, dy, ri + r[j + k]);
      ax[k] += f * dx;
      ay[k] += f * dy;
    }
  }
  // The tail continues the lane pattern (source j in lane j % kLanes).
  for (std::size_t k = 0; j < n; ++j, ++k) {
    const double dx = x[j] - xi, dy = y[j] - yi;
    const double f = m[j] / pair_cube(dx, dy, ri + r[j]);
    ax[k] += f * dx;
    ay[k] += f * dy;
  }
  sx += combine_lanes(ax);
  sy += combine_lanes(ay);
}

// accumulate_pairs for B targets at once: every source is loaded once per
// B targets (at large N the single-target loop is limited by cache
// bandwidth, not arithmetic). Each target's lanes see the same operations
// in the same order as in accumulate_pairs, so the results are bitwise
// identical to B separate calls.
template <std::size_t B>
inline void accumulate_pairs_block(const double* xi, const double* yi, const double* ri,
                                   const double* x, const double* y, const double* m,
                                   const double* r, std::size_t n, double* sx, double* sy) {
  double ax[B][kLanes] = {}, ay[B][kLanes] = {};
  std::size_t j = 0;
  for (; j + kLanes <= n; j += kLanes) {
#pragma omp simd
    for (std::size_t k = 0; k < kLanes; ++k) {
      const double xj = x[j + k], yj = y[j + k], mj = m[j + k], rj = r[j + k];
      for (std::size_t b = 0; b < B; ++b) {
        const double dx = xj - xi[b], dy = yj - yi[b];
        const double f = mj / pair_cube(dx, dy, ri[b] + rj);
        ax[b][k] += f * dx;
        ay[b][k] += f * dy;
      }
    }
  }
  for (std::size_t k = 0; j < n; ++j, ++k) {
    for (std::size_t b = 0; b < B; ++b) {
      const double dx = x[j] - xi[b], dy = y[j] - yi[b];
      const double f = m[j] / pair_cube(dx, dy, ri[b] + r[j]);
      ax[b][k] += f * dx;
      ay[b][k] += f * dy;
    }
  }
  for (std::size_t b = 0; b < B; ++b) {
    sx[b] += combine_lanes(ax[b]);
    sy[b] += combine_lanes(ay[b]);
  }
}

}  // namespace rubble::gravity_detail
