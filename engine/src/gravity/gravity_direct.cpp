// gravity_direct.cpp — exact pairwise self-gravity (see rubble/gravity.hpp).
//
// Each particle's acceleration is one call of the lane-split pair loop of
// pair_kernel.hpp over all sources j = 0..N-1 (the self pair contributes
// exactly zero), so the result of particle i depends only on the inputs:
// bitwise identical for any thread count and any OpenMP schedule.
// Accuracy: every pair term is IEEE-rounded (correctly rounded sqrt and
// division, no FMA contraction); the relative error of a particle's sum is a
// few ulp times the condition number of the sum (sum |a_ij| / |sum a_ij|).
#include <cmath>
#include <vector>

#include "gravity/pair_kernel.hpp"
#include "rubble/gravity.hpp"

namespace rubble {

using gravity_detail::accumulate_pairs;
using gravity_detail::combine_lanes;
using gravity_detail::kLanes;

void gravity_direct(const GravityInput& in, std::span<double> ax, std::span<double> ay,
                    int threads) {
  const std::size_t n = in.x.size();
  const double g = in.gravitational_constant;
  const double* x = in.x.data();
  const double* y = in.y.data();
  const double* m = in.mass.data();
  const double* r = in.radius.data();
  // Rows are independent; a static schedule only decides who computes them.
  // Rows go in blocks of kBlock (one pass over the sources per block); the
  // last rows singly: identical results either way.
  constexpr std::size_t kBlock = 4;
  const auto blocks = static_cast<long>(n / kBlock);
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1)
  for (long lb = 0; lb < blocks; ++lb) {
    const std::size_t i = static_cast<std::size_t>(lb) * kBlock;
    double sx[kBlock] = {}, sy[kBlock] = {};
    gravity_detail::accumulate_pairs_block<kBlock>(x + i, y + i, r + i, x, y, m, r, n, sx, sy);
    for (std::size_t b = 0; b < kBlock; ++b) {
      ax[i + b] = g * sx[b];
      ay[i + b] = g * sy[b];
    }
  }
  for (std::size_t i = n / kBlock * kBlock; i < n; ++i) {
    double sx = 0, sy = 0;
    accumulate_pairs(x[i], y[i], r[i], x, y, m, r, n, sx, sy);
    ax[i] = g * sx;
    ay[i] = g * sy;
  }
}

namespace {

// -sum_{j > i} m_j * phi(r_ij) for one i (to be multiplied by G m_i), pair
// potential of rubble/gravity.hpp: 1/r outside contact, (3 s^2 - r^2)/(2 s^3)
// inside; lane-split like accumulate_pairs.
inline double pair_phi(double dx, double dy, double s) {
  const double r2 = dx * dx + dy * dy;
  const double s2 = s * s;
  const bool out = r2 >= s2;
  const double num = out ? 1.0 : 3 * s2 - r2;
  const double den = out ? std::sqrt(r2) : 2 * s2 * s;
  return num / den;
}

double row_potential(std::size_t i, const double* x, const double* y, const double* m,
                     const double* r, std::size_t n) {
  const double xi = x[i], yi = y[i], ri = r[i];
  double acc[kLanes] = {};
  std::size_t j = i + 1;
  for (; j + kLanes <= n; j += kLanes) {
    for (std::size_t k = 0; k < kLanes; ++k) {
      acc[k] += m[j + k] * pair_phi(x[j + k] - xi, y[j + k] - yi, ri + r[j + k]);
    }
  }
  for (std::size_t k = 0; j < n; ++j, ++k) {
    acc[k] += m[j] * pair_phi(x[j] - xi, y[j] - yi, ri + r[j]);
  }
  return combine_lanes(acc);
}

}  // namespace

double gravity_potential_energy(const GravityInput& in, int threads) {
  const std::size_t n = in.x.size();
  const double g = in.gravitational_constant;
  // Per-row sums, added serially in row order: the total does not depend
  // on the thread count. Diagnostics only, so the buffer is allocated here.
  std::vector<double> partial(n, 0.0);
  const auto rows = static_cast<long>(n);
  // Rows shrink with i; round-robin chunks balance the triangle.
#pragma omp parallel for schedule(static, 16) num_threads(threads) if (threads > 1)
  for (long li = 0; li < rows; ++li) {
    const auto i = static_cast<std::size_t>(li);
    partial[i] = in.mass[i] *
                 row_potential(i, in.x.data(), in.y.data(), in.mass.data(), in.radius.data(), n);
  }
  double total = 0;
  for (double p : partial) total += p;
  return -g * total;
}

}  // namespace rubble
