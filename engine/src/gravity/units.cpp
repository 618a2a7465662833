// units.cpp — the paper's nondimensional units from a configuration.
#include <cmath>
#include <vector>

#include "rubble/error.hpp"
#include "rubble/gravity.hpp"
#include "rubble/units.hpp"

namespace rubble {

Units compute_units(std::span<const double> x, std::span<const double> y,
                    std::span<const double> radius, std::span<const double> mass,
                    double gravitational_constant) {
  const std::size_t n = x.size();
  if (n < 2) throw Error("compute_units: need at least 2 particles");
  std::vector<double> ax(n), ay(n);
  gravity_direct({x, y, mass, radius, gravitational_constant}, ax, ay, 1);
  Units u;
  double sum_d = 0, sum_m = 0, sum_g = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sum_d += 2 * radius[i];
    sum_m += mass[i];
    sum_g += std::sqrt(ax[i] * ax[i] + ay[i] * ay[i]);
  }
  const double dn = static_cast<double>(n);
  u.l0 = sum_d / dn;
  u.m_bar = sum_m / dn;
  u.g_bar = sum_g / dn;
  u.t0 = std::sqrt(u.l0 / u.g_bar);
  u.v0 = u.l0 / u.t0;
  u.sigma0 = u.m_bar / (u.t0 * u.t0);
  return u;
}

}  // namespace rubble
