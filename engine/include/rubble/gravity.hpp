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
// order, so results are bitwise identical for any thread count. IEEE
// arithmetic only (no fast-math), vectorised: ~0.45 ns per pair per core on
// AVX-512, the cost of a -ffast-math textbook loop; error = summation
// rounding only (~1e-16 sum_j |a_ij| / |a_i|).
void gravity_direct(const GravityInput& in, std::span<double> ax, std::span<double> ay,
                    int threads);

// Total gravitational potential energy (J), direct O(N^2), pair law above.
double gravity_potential_energy(const GravityInput& in, int threads);

// What the last GravityTree::accelerations() call did.
struct GravityTreeStats {
  int nodes = 0;                       // tree nodes built
  int leaves = 0;                      // leaves
  int depth = 0;                       // deepest leaf (root = 0)
  std::int64_t cell_interactions = 0;  // particle-cell multipole terms
  std::int64_t pair_interactions = 0;  // particle-particle terms (exact law)
  // The sort order came from the radix sort (the first call, a change of N,
  // or particles far from their previous order), not from the insertion
  // sort of the previous call's order; the order is the same either way.
  bool radix_sorted = false;
};
// Work for another thread while GravityTree builds its tree (sorting and
// building are serial): fn(context) runs on a second thread of the team, if
// there is one, else after the build; either way before the accelerations
// return, unless they throw on their arguments first (then fn does not
// run). fn must not throw (it runs inside an OpenMP region: catch and keep
// the error, as World does) nor touch the inputs or outputs.
struct GravitySideWork {
  void (*fn)(void* context) = nullptr;
  void* context = nullptr;
};

// One slice of a tree evaluation spread over several calls (World's
// Effects::gravity_sliced): only the groups gi with begin <= gi % count <
// end are evaluated (their members' ax, ay written, all others left alone). With
// build = false the tree of the last build is reused: its cells (and their
// multipoles) keep the positions they were built from, while targets and
// the near-field particles are read from the call's positions, so the
// exact pair law (every overlapping pair included) is always current and
// only the far field lags.
struct GravitySlice {
  int begin = 0, end = 1;
  int count = 1;
  bool build = true;
};

// Barnes-Hut quadtree with multipole moments up to the hexadecapole (order
// 4, default; order 2 = monopole + quadrupole, see set_order: for flat cells
// the quadrupole's truncation errors add up coherently, and order 4 is ~20x
// more accurate at the same theta for ~20% more time). At theta = 0.5 the
// relative force error on a 3000-particle disk is 1.8e-5 (median), 2.6e-4
// (99th percentile); bench/results/gravity-*.md. Allocates only when
// the particle count (or thread count) grows past what it has seen;
// deterministic build and traversal (same tree for the same positions,
// results bitwise independent of the thread count).
//
// Opening criterion, per group of 16 particles consecutive in Morton
// order (one tree walk per group): a cell is used as a multipole only if
// the distance d from its centre of mass to the group's bounding box
// satisfies d > l / theta + delta (l = longest side of the box of the cell's
// centres, delta = offset of its centre of mass from the box centre; Barnes
// 1994) and no sphere of the cell can touch a sphere of the group. All other
// interactions, including every overlapping pair, use the exact pair law
// above. Both fields are evaluated in single precision on offsets taken in
// double from the group's first particle (relative error ~1e-7 per term,
// far below the multipole error): the near field in metres (distances and
// radii must lie in [1e-12, 1e12]), the far field in units of the box of
// all centres, where nothing can overflow (the smallest cells' highest
// moments flush towards zero only when the box exceeds ~1e8 leaf sizes).
class GravityTree {
 public:
  GravityTree();
  ~GravityTree();
  GravityTree(GravityTree&&) noexcept;
  GravityTree& operator=(GravityTree&&) noexcept;
  void reserve(int n);
  // Particles per leaf (default 32, in [1, 1024]); throws rubble::Error.
  void set_leaf_size(int leaf_size);
  // Multipole expansion order: 2 = monopole + quadrupole, 3 adds the
  // octupole, 4 (default) the hexadecapole. Throws rubble::Error otherwise.
  void set_order(int order);
  // theta: opening angle in (0, 1.5]; cells with size/distance < theta use
  // multipoles. Throws rubble::Error for mismatched spans or a bad theta.
  void accelerations(const GravityInput& in, double theta, std::span<double> ax,
                     std::span<double> ay, int threads, GravitySideWork side = {},
                     GravitySlice slice = {});
  // A slice without build evaluated by a team the caller has opened (World
  // runs it in its contact pass's team, one parallel region less per step),
  // with the same results as accelerations(): prepare_slice() before the
  // region (checks as accelerations(); moves the targets to `in`), then
  // every thread of the team calls evaluate_slice_in_team() (a worksharing
  // loop without a closing barrier: synchronise before reading ax, ay),
  // then finish_slice() after the region (stats).
  void prepare_slice(const GravityInput& in, double theta, std::span<double> ax,
                     std::span<double> ay, int threads, GravitySlice slice);
  void evaluate_slice_in_team(const GravityInput& in, std::span<double> ax, std::span<double> ay,
                              GravitySlice slice);
  void finish_slice();
  // Sorts and builds the tree of `in` without evaluating anything (a world
  // restored between two builds rebuilds the tree its slices use).
  void build(const GravityInput& in, double theta);
  // A tree of n particles was built (a slice with build = false may run).
  bool built_for(int n) const;
  const GravityTreeStats& stats() const;

 private:
  struct Impl;
  Impl* impl_;
};

}  // namespace rubble
