// rubble/gravity.hpp — self-gravity between spheres in a plane.
//
// Pair law (3D Newtonian, spheres confined to the plane z = 0): for centre
// distance r and contact distance s = r_i + r_j,
//   r >= s : F = G m_i m_j / r^2,        U = -G m_i m_j / r
//   r <  s : F = G m_i m_j r / s^3,      U = -G m_i m_j (3 s^2 - r^2) / (2 s^3)
// Outside contact this is exact for uniform spheres (shell theorem). Inside
// (overlapping pairs, at most ~1% of a radius in practice) the force falls
// linearly to zero at coincident centres: finite and continuous at r = s,
// never inf/NaN, and the potential is continuous with it.
#pragma once

#include <cstdint>
#include <span>

namespace rubble {

struct GravityInput {
  std::span<const double> x, y, mass, radius;  // (N)
  double gravitational_constant = 6.674e-11;
};

// Accelerations (m/s^2, not forces) written to ax, ay (N each).
// Direct summation: each particle's sum runs over j = 0..N-1 in a fixed
// order, so results are bitwise identical for any thread count.
void gravity_direct(const GravityInput& in, std::span<double> ax, std::span<double> ay,
                    int threads);

// Total gravitational potential energy (J), direct O(N^2), pair law above.
double gravity_potential_energy(const GravityInput& in, int threads);

// Barnes-Hut quadtree with monopole + quadrupole moments. Allocates only when
// the particle count grows past what it has seen; deterministic build and
// traversal (same tree for the same positions, independent of threads).
class GravityTree {
 public:
  GravityTree();
  ~GravityTree();
  GravityTree(GravityTree&&) noexcept;
  GravityTree& operator=(GravityTree&&) noexcept;
  void reserve(int n);
  // theta: opening angle; cells with size/distance < theta use multipoles.
  void accelerations(const GravityInput& in, double theta, std::span<double> ax,
                     std::span<double> ay, int threads);

 private:
  struct Impl;
  Impl* impl_;
};

}  // namespace rubble
