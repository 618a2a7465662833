// naive_fastmath.cpp — see naive_fastmath.hpp. Compiled with -ffast-math:
// the compiler may reorder the sums and use approximate reciprocals, which
// is what makes it fast and why the engine does not do it.
#include "gravity/naive_fastmath.hpp"

#include <cmath>

namespace rubble::baseline {

void naive_direct_fastmath(const double* x, const double* y, const double* mass, std::size_t n,
                           double gravitational_constant, double* ax, double* ay) {
  for (std::size_t i = 0; i < n; ++i) {
    double sx = 0, sy = 0;
    for (std::size_t j = 0; j < n; ++j) {
      // A select, not `if (j == i) continue;`: GCC 12 does not vectorise
      // the loop with the early continue (3.8 instead of 0.5 ns per pair).
      const double dx = x[j] - x[i], dy = y[j] - y[i];
      const double r2 = dx * dx + dy * dy;
      const double f = j != i ? gravitational_constant * mass[j] / (r2 * std::sqrt(r2)) : 0.0;
      sx += f * dx;
      sy += f * dy;
    }
    ax[i] = sx;
    ay[i] = sy;
  }
}

}  // namespace rubble::baseline
