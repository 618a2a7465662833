// stress.cpp — particle-scale stress tensor, eq. 3 of Huang et al. (after
// Nicot et al. 2013 and Yan & Regueiro 2019, with the rotational terms).
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>

#include "rubble/analysis.hpp"
#include "rubble/error.hpp"

namespace rubble {

namespace {

void check_lengths(const StressInput& in, std::size_t n_out, const char* call) {
  const std::size_t n = in.radius.size();
  if (in.inertia.size() != n || in.omega.size() != n || in.torque.size() != n) {
    throw Error(std::string(call) +
                ": radius, inertia, omega and torque must have the same length");
  }
  if (n_out != 4 * n) {
    throw Error(std::string(call) + ": output must hold 4 values per particle (" +
                std::to_string(4 * n) + "), got " + std::to_string(n_out));
  }
  for (std::size_t c = 0; c < in.contacts.size(); ++c) {
    const Contact& k = in.contacts[c];
    if (k.i < 0 || k.j < 0 || static_cast<std::size_t>(k.i) >= n ||
        static_cast<std::size_t>(k.j) >= n || k.i == k.j) {
      throw Error(std::string(call) + ": contact " + std::to_string(c) +
                  " (i=" + std::to_string(k.i) + ", j=" + std::to_string(k.j) +
                  "): particle index out of range or i == j");
    }
  }
}

}  // namespace

void stress_moment(const StressInput& in, std::span<double> out_moment) {
  check_lengths(in, out_moment.size(), "stress_moment");
  const std::size_t n = in.radius.size();

  // Inertial terms of eq. 3: J w^2 on the diagonal, +J dw/dt above and
  // -J dw/dt below it, where J dw/dt is the total torque on the particle.
  for (std::size_t p = 0; p < n; ++p) {
    const double spin = in.inertia[p] * in.omega[p] * in.omega[p];
    out_moment[4 * p + 0] = spin;
    out_moment[4 * p + 1] = in.torque[p];
    out_moment[4 * p + 2] = -in.torque[p];
    out_moment[4 * p + 3] = spin;
  }

  // Contact terms f (x) r, in contact list order (fixed summation order).
  // On i: f = -fn n + ft t with t = (-n_y, n_x), r = (r_i - overlap/2) n;
  // on j: -f at r = -(r_j - overlap/2) n (rubble/contact.hpp).
  for (const Contact& k : in.contacts) {
    const double fx = -k.fn * k.nx - k.ft * k.ny;
    const double fy = -k.fn * k.ny + k.ft * k.nx;
    const double ri = in.radius[k.i] - 0.5 * k.overlap;
    const double rj = in.radius[k.j] - 0.5 * k.overlap;
    double* mi = &out_moment[4 * static_cast<std::size_t>(k.i)];
    double* mj = &out_moment[4 * static_cast<std::size_t>(k.j)];
    const double rix = ri * k.nx, riy = ri * k.ny;
    mi[0] += fx * rix;
    mi[1] += fx * riy;
    mi[2] += fy * rix;
    mi[3] += fy * riy;
    // (-f) (x) (-r_j n) = f (x) (r_j n).
    const double rjx = rj * k.nx, rjy = rj * k.ny;
    mj[0] += fx * rjx;
    mj[1] += fx * rjy;
    mj[2] += fy * rjx;
    mj[3] += fy * rjy;
  }
}

void particle_stress(const StressInput& in, std::span<const double> area, double scale,
                     std::span<double> out_stress) {
  stress_moment(in, out_stress);
  const std::size_t n = in.radius.size();
  if (area.size() != n) {
    throw Error("particle_stress: area must have one value per particle (" + std::to_string(n) +
                "), got " + std::to_string(area.size()));
  }
  // sigma = M / A (divided first, so scale = 1 gives exactly M / A);
  // undefined (NaN) without a positive area.
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t p = 0; p < n; ++p) {
    const double a = area[p];
    for (std::size_t k = 0; k < 4; ++k) {
      out_stress[4 * p + k] = a > 0 ? out_stress[4 * p + k] / a * scale : kNaN;
    }
  }
}

double nondimensional_stress_scale(const Units& units) {
  if (!(units.sigma0 > 0) || !std::isfinite(units.sigma0)) {
    throw Error("nondimensional_stress_scale: sigma0 = " + std::to_string(units.sigma0) +
                ": must be positive and finite");
  }
  return 1.0 / units.sigma0;
}

}  // namespace rubble
