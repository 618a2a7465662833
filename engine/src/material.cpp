// material.cpp — material validation, effective moduli, Hertz reference
// values and the restitution -> damping mapping.
#include <cmath>
#include <map>
#include <mutex>
#include <numbers>

#include "rubble/error.hpp"
#include "rubble/material.hpp"

namespace rubble {

namespace {

void require(bool ok, const char* field, double value, const char* reason) {
  if (!ok) {
    throw Error(std::string("material ") + field + " = " + std::to_string(value) + ": " + reason);
  }
}

// Restitution of the nondimensional clipped Hertz collision
//   x'' = -max(0, x^(3/2) + c x^(1/4) x'),  x(0) = 0, x'(0) = 1,
// integrated with classical RK4 until x returns to 0; returns -x'(end).
// c = A sqrt(3/2) (see hertz_damping_constant).
double clipped_hertz_restitution(double c) {
  auto accel = [c](double x, double v) {
    if (x <= 0) return 0.0;
    const double f = x * std::sqrt(x) + c * std::sqrt(std::sqrt(x)) * v;
    return f > 0 ? -f : 0.0;
  };
  // The undamped collision lasts ~3.2 time units; h = 2e-4 gives e to ~1e-7.
  const double h = 2e-4;
  double x = 0, v = 1;
  for (int k = 0; k < 200000; ++k) {
    const double k1x = v, k1v = accel(x, v);
    const double k2x = v + 0.5 * h * k1v, k2v = accel(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
    const double k3x = v + 0.5 * h * k2v, k3v = accel(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
    const double k4x = v + h * k3v, k4v = accel(x + h * k3x, v + h * k3v);
    const double xn = x + h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
    const double vn = v + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    if (k > 0 && xn <= 0) {
      // Separation: the last stretch is force free (x small), so the speed at
      // x = 0 is the current one to within O(h x^(3/2)).
      return -vn;
    }
    x = xn;
    v = vn;
  }
  return 0.0;  // never separated: fully damped
}

}  // namespace

void validate(const Material& m) {
  require(std::isfinite(m.youngs_modulus) && m.youngs_modulus > 0, "youngs_modulus",
          m.youngs_modulus, "must be > 0 (Pa)");
  require(std::isfinite(m.poisson_ratio) && m.poisson_ratio >= 0 && m.poisson_ratio < 0.5,
          "poisson_ratio", m.poisson_ratio, "must be in [0, 0.5)");
  require(std::isfinite(m.friction) && m.friction >= 0, "friction", m.friction, "must be >= 0");
  require(std::isfinite(m.restitution_n) && m.restitution_n > 0 && m.restitution_n <= 1,
          "restitution_n", m.restitution_n, "must be in (0, 1]");
  require(std::isfinite(m.restitution_s) && m.restitution_s > 0 && m.restitution_s <= 1,
          "restitution_s", m.restitution_s, "must be in (0, 1]");
  require(std::isfinite(m.shape_beta) && m.shape_beta >= 0, "shape_beta", m.shape_beta,
          "must be >= 0");
  require(std::isfinite(m.density) && m.density > 0, "density", m.density, "must be > 0 (kg/m^3)");
}

double effective_youngs(const Material& m) {
  const double nu = m.poisson_ratio;
  return 1.0 / (2.0 * (1.0 - nu * nu) / m.youngs_modulus);
}

double effective_shear(const Material& m) {
  const double nu = m.poisson_ratio;
  return 1.0 / (2.0 * 2.0 * (2.0 - nu) * (1.0 + nu) / m.youngs_modulus);
}

double sphere_mass(const Material& m, double r) {
  return m.density * 4.0 / 3.0 * std::numbers::pi * r * r * r;
}

double sphere_inertia(const Material& m, double r) {
  return 0.4 * sphere_mass(m, r) * r * r;
}

double hertz_damping_constant(double restitution) {
  if (!(restitution > 0 && restitution <= 1)) {
    throw Error("restitution = " + std::to_string(restitution) + ": must be in (0, 1]");
  }
  if (restitution == 1.0) return 0.0;
  static std::mutex mutex;
  static std::map<double, double> cache;
  std::lock_guard<std::mutex> lock(mutex);
  if (auto it = cache.find(restitution); it != cache.end()) return it->second;
  // e(c) decreases monotonically with c; bracket then bisect to ~1e-12.
  double lo = 0, hi = 1;
  while (clipped_hertz_restitution(hi) > restitution) hi *= 2;
  for (int it = 0; it < 50; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (clipped_hertz_restitution(mid) > restitution) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  const double a = 0.5 * (lo + hi) / std::sqrt(1.5);
  cache[restitution] = a;
  return a;
}

double hertz_contact_time(const Material& m, double r1, double r2, double speed) {
  const double reff = r1 * r2 / (r1 + r2);
  const double m1 = sphere_mass(m, r1), m2 = sphere_mass(m, r2);
  const double meff = m1 * m2 / (m1 + m2);
  const double es = effective_youngs(m);
  return 2.8683 * std::pow(meff * meff / (reff * es * es * speed), 0.2);
}

double hertz_max_overlap(const Material& m, double r1, double r2, double speed) {
  const double reff = r1 * r2 / (r1 + r2);
  const double m1 = sphere_mass(m, r1), m2 = sphere_mass(m, r2);
  const double meff = m1 * m2 / (m1 + m2);
  const double es = effective_youngs(m);
  return std::pow(15.0 * meff * speed * speed / (16.0 * es * std::sqrt(reff)), 0.4);
}

}  // namespace rubble
