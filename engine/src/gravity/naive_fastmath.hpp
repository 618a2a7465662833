// naive_fastmath.hpp — the textbook direct-gravity double loop, built with
// -O3 -march=native -ffast-math in its own library (rubble_gravity_baseline).
// It is a yardstick for benchmarks only: the engine never calls it and is
// never built with -ffast-math.
#pragma once

#include <cstddef>

namespace rubble::baseline {

// a_i = sum_{j != i} G m_j (r_j - r_i) / |r_j - r_i|^3 for point masses, one
// thread, no overlap treatment (coincident points give inf/NaN).
void naive_direct_fastmath(const double* x, const double* y, const double* mass, std::size_t n,
                           double gravitational_constant, double* ax, double* ay);

}  // namespace rubble::baseline
