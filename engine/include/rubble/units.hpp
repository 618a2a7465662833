// rubble/units.hpp — the paper's nondimensional units (Sec. 3.1).
#pragma once

#include <span>

namespace rubble {

// l0 = mean diameter; g_bar = (G/N) sum_i sum_{j!=i} m_j/|r_j - r_i|^2 (the
// mean gravitational acceleration magnitude, pre-impact); t0 = sqrt(l0/g_bar);
// v0 = l0/t0; sigma0 = m_bar/t0^2 (2D stress is force per length, N/m = kg/s^2);
// m_bar = mean particle mass.
struct Units {
  double l0 = 1;       // m
  double g_bar = 1;    // m/s^2
  double t0 = 1;       // s
  double v0 = 1;       // m/s
  double sigma0 = 1;   // kg/s^2 (N/m)
  double m_bar = 1;    // kg
};

// Computes the units from a configuration with the same pairwise
// gravity kernel the engine uses (direct summation, overlapping pairs
// treated as in gravity.hpp). Throws rubble::Error for fewer than 2 particles.
Units compute_units(std::span<const double> x, std::span<const double> y,
                    std::span<const double> radius, std::span<const double> mass,
                    double gravitational_constant);

}  // namespace rubble
