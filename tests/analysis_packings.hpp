// analysis_packings.hpp — hand-built packings with known geometry for the
// analysis tests (test_quadrons, test_stress, test_metrics).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

#include "rubble/contact.hpp"

namespace rubble::test {

struct Packing {
  std::vector<double> x, y, r, m, J, w, tq;  // (N)
  std::vector<Contact> contacts;

  int add(double px, double py, double radius) {
    x.push_back(px);
    y.push_back(py);
    r.push_back(radius);
    // Spheres of rho = 3400 kg/m^3: m = rho 4/3 pi r^3, J = 2/5 m r^2.
    const double mass = 3400.0 * 4.0 / 3.0 * std::numbers::pi * radius * radius * radius;
    m.push_back(mass);
    J.push_back(0.4 * mass * radius * radius);
    w.push_back(0.0);
    tq.push_back(0.0);
    return static_cast<int>(x.size()) - 1;
  }
  std::size_t size() const { return x.size(); }

  // A contact i < j along the centre line with overlap r_i + r_j - d (which
  // may be <= 0 for hand-made networks; the analysis only needs the geometry).
  void link(int i, int j, double fn = 0, double ft = 0) {
    if (i > j) std::swap(i, j);
    const double dx = x[j] - x[i], dy = y[j] - y[i];
    const double d = std::hypot(dx, dy);
    Contact c;
    c.i = i;
    c.j = j;
    c.nx = dx / d;
    c.ny = dy / d;
    c.overlap = r[i] + r[j] - d;
    c.fn = fn;
    c.ft = ft;
    contacts.push_back(c);
  }

  // Contacts for every pair closer than r_i + r_j + tol, in (i, j) order.
  void link_touching(double fn, double tol) {
    contacts.clear();
    for (std::size_t i = 0; i < size(); ++i) {
      for (std::size_t j = i + 1; j < size(); ++j) {
        const double d = std::hypot(x[j] - x[i], y[j] - y[i]);
        if (d < r[i] + r[j] + tol) link(static_cast<int>(i), static_cast<int>(j), fn);
      }
    }
  }
};

// Parallelogram L x M of a hexagonal lattice with spacing a.
inline Packing hex_parallelogram(int L, int M, double a, double radius, double fn = 0) {
  Packing p;
  for (int j = 0; j < M; ++j) {
    for (int i = 0; i < L; ++i) p.add(a * (i + 0.5 * j), a * j * std::sqrt(3.0) / 2, radius);
  }
  p.link_touching(fn, 1e-9 * a);
  return p;
}

// Hexagon of `rings` rings around a centre particle at the origin; the
// centre is left out when `vacancy`.
inline Packing hex_hexagon(int rings, double a, double radius, bool vacancy, double fn = 0) {
  Packing p;
  for (int j = -rings; j <= rings; ++j) {
    for (int i = -rings; i <= rings; ++i) {
      if (std::abs(i + j) > rings) continue;
      if (vacancy && i == 0 && j == 0) continue;
      p.add(a * (i + 0.5 * j), a * j * std::sqrt(3.0) / 2, radius);
    }
  }
  p.link_touching(fn, 1e-9 * a);
  return p;
}

// L x M square lattice with spacing a.
inline Packing square_grid(int L, int M, double a, double radius, double fn = 0) {
  Packing p;
  for (int j = 0; j < M; ++j) {
    for (int i = 0; i < L; ++i) p.add(a * i, a * j, radius);
  }
  p.link_touching(fn, 1e-9 * a);
  return p;
}

// A disordered bi-disperse-like packing: a jittered hexagonal lattice with
// radii in [0.45, 0.56] a and a fraction of sites left empty, so that it has
// voids of many shapes, rattlers and non-convex cells. Deterministic for a
// seed (uniform numbers from the raw 64-bit engine, not std distributions).
inline Packing disordered(int L, int M, double a, std::uint64_t seed, double empty_fraction,
                          double fn = 1.0) {
  std::mt19937_64 rng(seed);
  auto uniform = [&rng] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  Packing p;
  for (int j = 0; j < M; ++j) {
    for (int i = 0; i < L; ++i) {
      const double jx = (uniform() - 0.5) * 0.08 * a, jy = (uniform() - 0.5) * 0.08 * a;
      const double radius = a * (0.45 + 0.11 * uniform());
      if (uniform() < empty_fraction) continue;
      p.add(a * (i + 0.5 * j) + jx, a * j * std::sqrt(3.0) / 2 + jy, radius);
    }
  }
  p.link_touching(fn, 0.0);
  // Varied forces: fn in [0.5, 1.5] fn.
  for (Contact& c : p.contacts) c.fn = fn * (0.5 + uniform());
  return p;
}

}  // namespace rubble::test
