// gravity_direct.cpp — exact pairwise self-gravity (see rubble/gravity.hpp).
#include <cmath>
#include <vector>

#include "rubble/gravity.hpp"

namespace rubble {

// Reference implementation: each particle's sum over j in index order.
void gravity_direct(const GravityInput& in, std::span<double> ax, std::span<double> ay,
                    int threads) {
  const std::size_t n = in.x.size();
  const double g = in.gravitational_constant;
#pragma omp parallel for schedule(static) num_threads(threads)
  for (std::size_t i = 0; i < n; ++i) {
    double sx = 0, sy = 0;
    for (std::size_t j = 0; j < n; ++j) {
      if (j == i) continue;
      const double dx = in.x[j] - in.x[i], dy = in.y[j] - in.y[i];
      const double r2 = dx * dx + dy * dy;
      const double s = in.radius[i] + in.radius[j];
      double f;  // G m_j / r^3 (or s^3 inside contact)
      if (r2 >= s * s) {
        const double r = std::sqrt(r2);
        f = g * in.mass[j] / (r2 * r);
      } else {
        f = g * in.mass[j] / (s * s * s);
      }
      sx += f * dx;
      sy += f * dy;
    }
    ax[i] = sx;
    ay[i] = sy;
  }
}

double gravity_potential_energy(const GravityInput& in, int threads) {
  const std::size_t n = in.x.size();
  const double g = in.gravitational_constant;
  double total = 0;
  // Fixed reduction order: per-i partial sums, added serially.
  std::vector<double> partial(n, 0.0);
#pragma omp parallel for schedule(static) num_threads(threads)
  for (std::size_t i = 0; i < n; ++i) {
    double s_i = 0;
    for (std::size_t j = i + 1; j < n; ++j) {
      const double dx = in.x[j] - in.x[i], dy = in.y[j] - in.y[i];
      const double r2 = dx * dx + dy * dy;
      const double s = in.radius[i] + in.radius[j];
      const double mm = in.mass[i] * in.mass[j];
      if (r2 >= s * s) {
        s_i -= g * mm / std::sqrt(r2);
      } else {
        s_i -= g * mm * (3 * s * s - r2) / (2 * s * s * s);
      }
    }
    partial[i] = s_i;
  }
  for (double p : partial) total += p;
  return total;
}

}  // namespace rubble
