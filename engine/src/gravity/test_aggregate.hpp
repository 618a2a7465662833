// test_aggregate.hpp — deterministic disk-shaped bi-disperse aggregates for
// tests and benchmarks (engine-internal; not a formation scenario: no
// dynamics, just a dense random packing).
//
//   rubble::TestAggregateDef def;  // 3000 particles, d = 5 / 10 m, phi = 0.77
//   def.n = 12000;
//   rubble::TestAggregate a = rubble::make_test_aggregate(def);
//   rubble::GravityInput in{a.x, a.y, a.mass, a.radius};
#pragma once

#include <cstdint>
#include <vector>

namespace rubble {

struct TestAggregateDef {
  int n = 3000;               // particles; even ids are large, odd ids small
  double small_radius = 2.5;  // m
  double large_radius = 5.0;  // m
  double density = 3400;      // kg/m^3 (mass = density 4/3 pi r^3)
  double filling = 0.77;      // particle area / disk area
  std::uint64_t seed = 1;     // std::mt19937_64 seed
};

struct TestAggregate {
  std::vector<double> x, y, radius, mass;  // (n)
  double disk_radius = 0;                  // radius of the confining disk (m)
  double max_overlap = 0;                  // largest pair overlap left (m), <= 0
  int iterations = 0;                      // relaxation sweeps used
};

// Random non-overlapping placement in a disk centred at the origin: centres
// uniform in the disk (rejection sampling from 53-bit uniforms of
// std::mt19937_64, so the same on every platform: no std distributions),
// then overlaps are relaxed by repeated pairwise separation sweeps in a fixed
// order until no pair overlaps. Throws rubble::Error for invalid parameters or
// if the relaxation does not converge (filling too close to jamming).
TestAggregate make_test_aggregate(const TestAggregateDef& def);

}  // namespace rubble
