// test_gas.hpp — a reproducible colliding gas of spheres and the world
// definition without gravity, shared by the world, contact and determinism
// tests.
#pragma once

#include <cmath>
#include <cstdint>

#include "rubble/world.hpp"

namespace rubble::test {

// A deterministic jittered-grid gas of n bidisperse spheres (cell 10.5 m,
// no initial overlaps) with random velocities of ~0.5 m/s: it collides a
// lot.
inline void fill_gas(World& w, int n, unsigned seed) {
  std::uint64_t s = seed * 6364136223846793005ull + 1442695040888963407ull;
  auto next = [&s] {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(s >> 11) * 0x1.0p-53;
  };
  const int side = static_cast<int>(std::ceil(std::sqrt(n)));
  for (int k = 0; k < n; ++k) {
    const double r = (k % 2) ? 2.5 : 5.0;
    const double jitter = 5.25 - r;
    w.add_particle({.x = 10.5 * (k % side) + jitter * (next() - 0.5),
                    .y = 10.5 * (k / side) + jitter * (next() - 0.5),
                    .radius = r,
                    .vx = next() - 0.5,
                    .vy = next() - 0.5,
                    .omega = 0.1 * (next() - 0.5)});
  }
}

// A world with no gravity and the paper's material.
inline WorldDef free_def(int capacity, double dt, double restitution = 0.4) {
  WorldDef def = default_world_def();
  def.capacity = capacity;
  def.dt = dt;
  def.material.restitution_n = restitution;
  def.material.restitution_s = restitution;
  def.effects.gravity = GravityMode::kNone;
  return def;
}

}  // namespace rubble::test
