// gravity_tree_impl.hpp — the Barnes-Hut quadtree's data (engine-internal):
// the multipole terms, the node and cell-record layouts, the per-thread
// interaction lists and GravityTree::Impl. The stages that fill them are in
// gravity_tree_build.cpp (stages 1-4: keys, sort, build, compact) and
// gravity_tree_walk.cpp (stage 5: walks and sums); gravity_tree.cpp holds
// the public API.
//
//
// Each call rebuilds the tree (for N = 3000 this costs ~10% of the call;
// only the sort starts from the previous call's order) in five stages, all
// inside one OpenMP parallel region:
//   1. bounding box and 42-bit Morton keys of the particle centres;
//   2. the particles sorted by (key, index): equal keys keep their index
//      order, so the order is a pure function of the positions (no hashing,
//      no pointer order, no thread dependence), whichever sort finds it
//      (an insertion sort from the previous call's order, which is nearly
//      sorted within a run, or a radix sort);
//   3. particle data gathered in that order (structure of arrays);
//   4. recursive build: a node splits at the first Morton level at which its
//      keys differ (chains of single-child cells are skipped, so there are at
//      most 2N - 1 nodes) unless it holds <= leaf_size particles or all its
//      keys are equal (coincident centres: a bucket leaf, so never infinite
//      recursion); multipole moments are computed for leaves from their
//      particles and shifted to the parents bottom-up; large subtrees are
//      OpenMP tasks, node ids are fixed by the tree (see build()), and the
//      nodes are then copied densely into the traversal arrays;
//   5. traversal per group of kGroup = 16 consecutive particles in Morton
//      order: one walk of the tree builds the group's interaction lists
//      (ids of accepted cells; index ranges of the particles of opened
//      leaves), then the group's particles, 16 at a time in SIMD lanes, sum
//      them in list order. A particle's result depends only on its group's
//      lists, so it is identical for any thread count and schedule.
// Both fields are summed in single precision (8 lanes per AVX2 register;
// see accumulate_cells and accumulate_near), on offsets rounded from double.
// Where the time goes (N = 3000, theta = 0.5, one thread, AVX2, perf
// samples; all double -> both fields float, 2.37 -> 1.40 ms): exact pairs
// 44% -> 29%, multipole terms and list preparation 37% -> 50%, walks 6% ->
// 9%, build 5% -> 8%, sort 2% -> 4%. Since then whole groups per chunk,
// the sort from the previous order, fmadd() and the folded constants
// (kTermScale) brought a call to 1.19 ms, and the far field's two loops
// per block of cells (accumulate_cells) took 7.5% off that
// (bench/results/performance-*.md). Now: multipole terms 28%, their u and
// 1/r 5.5%, the near sources' copy 4.4%, exact pairs 31% (a square root
// and a division per pair and direction: the divider's rate, and a
// vrsqrtps estimate plus a Newton step was no faster), walks 12%, build 5%,
// sort 3.5%.
// All buffers are sized by reserve() or the first call with a larger N (or
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "morton.hpp"
#include "rubble/gravity.hpp"

// The tree's own types, apart from the rest of the engine.
namespace rubble::barnes_hut {

constexpr int kKeyBits = morton::kBits;  // per axis: 42-bit Morton keys
constexpr int kRadixBits = 11;           // 4 passes cover the 42 key bits
constexpr std::size_t kRadixSize = std::size_t{1} << kRadixBits;
// A node splits at most once per Morton level, so the traversal stack never
// holds more than 3 * kKeyBits + 1 entries.
constexpr int kStackSize = 4 * kKeyBits + 4;

// Multipole moments of a cell about its centre of mass c, in complex form
// (w = x_k - c as the complex number w = wx + i wy):
//   mu_ab = sum_k m_k w^a conj(w)^b,  a >= b, a + b <= 4
// (mu_ba = conj(mu_ab)). Index of mu_ab in the arrays below:
//   (0,0) (1,0) (1,1) (2,0) (2,1) (2,2) (3,0) (3,1) (4,0)
//     0     1     2     3     4     5     6     7     8
constexpr int kMoments = 9;
constexpr int moment_index(int a, int b) {
  constexpr int table[5][5] = {{0, -1, -1, -1, -1},
                               {1, 2, -1, -1, -1},
                               {3, 4, 5, -1, -1},
                               {6, 7, -1, -1, -1},
                               {8, -1, -1, -1, -1}};
  return table[a][b];
}

struct Complex {
  double re = 0, im = 0;
};
inline Complex operator*(Complex a, Complex b) {
  return {a.re * b.re - a.im * b.im, a.re * b.im + a.im * b.re};
}
inline Complex conj(Complex a) {
  return {a.re, -a.im};
}

struct Node {
  // Traversal data.
  double cx = 0, cy = 0;  // centre of mass (m)
  double open = 0;        // accept the cell only beyond this distance (m)
  double reach = 0;       // max distance from the centre of mass to a sphere's surface (m)
  Complex mu[kMoments];   // moments about the centre of mass (kg m^(a+b))
  // Structure.
  std::uint32_t begin = 0, end = 0;  // particle range in sorted order
  std::uint32_t first_child = 0;     // children are contiguous
  std::uint32_t n_children = 0;      // 0 for a leaf
  // Build data: bounding box of the centres, largest radius.
  double xmin = 0, xmax = 0, ymin = 0, ymax = 0, rmax = 0;
};

// What the traversal reads of every node it visits, apart from the rest so
// that a walk touches 48 bytes per node (the moments are read only for
// accepted cells).
struct NodeHot {
  double cx, cy, open, reach;
  std::uint32_t begin, end, first_child, n_children;
};

// The multipole terms of the 3D potential of a flat cell at a point of its
// plane. With d the vector from the centre of mass to the target (complex
// z, r = |z|) and psi the in-plane angle between d and w, the Legendre
// expansion 1/|d - w| = sum_n |w|^n P_n(cos psi) / r^(n+1) and the cosine
// series P_n(cos psi) = sum_k c_nk cos(k psi) give
//   phi = -G sum_nk c_nk Re(conj(A_nk) z^k) / r^(n+k+1),
//   A_nk = sum m |w|^(n-k) w^k = mu_((n+k)/2, (n-k)/2).
// The n = 1 terms vanish about the centre of mass. Unlike a 3D cell, an
// isotropic flat cell has non-zero k = 0 terms (a 3D quadrupole Q_zz = -T),
// and their errors add up coherently over all cells: that is why the tree
// offers the expansion beyond the quadrupole.
struct Term {
  int n, k;    // Legendre degree, Fourier order
  double c;    // c_nk
  int moment;  // index of A_nk
};
constexpr Term kTerms[] = {
    {0, 0, 1.0, moment_index(0, 0)},        // P0 = 1
    {2, 0, 0.25, moment_index(1, 1)},       // P2 = 1/4 + 3/4 cos 2psi
    {2, 2, 0.75, moment_index(2, 0)},       //
    {3, 1, 0.375, moment_index(2, 1)},      // P3 = 3/8 cos psi + 5/8 cos 3psi
    {3, 3, 0.625, moment_index(3, 0)},      //
    {4, 0, 9.0 / 64, moment_index(2, 2)},   // P4 = 9/64 + 5/16 cos 2psi
    {4, 2, 5.0 / 16, moment_index(3, 1)},   //      + 35/64 cos 4psi
    {4, 4, 35.0 / 64, moment_index(4, 0)},  //
};
// A cell's traversal record: the moment parts of the terms in single
// precision, scaled to the call's units (lengths / lambda, masses / M_total;
// see compact()), packed into one 64-byte cache line (the real moments
// M, T, mu_22 count once, complex ones twice):
//   pad pad | M T | re,im mu_20 | re,im mu_21 | re,im mu_30 | mu_22 | re,im mu_31 | re,im mu_40 |
//   pad
// The centre of mass stays in double (NodeHot): a group takes its offset
// from the group's origin in double before rounding it.
constexpr std::size_t kRecord = 16;
// Where each term's moment parts sit in the record: the real part at re,
// the imaginary part at im (-1 for real moments).
struct FieldOf {
  int re, im;
};
constexpr FieldOf kTermFields[] = {{2, -1}, {3, -1},  {4, 5},   {6, 7},
                                   {8, 9},  {10, -1}, {11, 12}, {13, 14}};
// The factor each term's moment is stored with: a constant of cell_term()
// folded into the record, so that no lane multiplies by it (the far field
// is bound by its multiplies: AVX2 has two multiply/FMA ports). All are
// exact in binary (3/2, 15/8, 35/16), so a stored value differs from the
// unscaled one only by the double rounding of its unit; the new constants
// 7/3 and 0.2 of cell_term() are rounded to float (3e-8 relative).
constexpr double kTermScale[] = {1, 1, 1.5, 1.875, 1.875, 1, 1, 2.1875};

// Targets evaluated together: a whole group, 16 floats in two AVX2
// registers, vectorised over the targets rather than over the sources, so the
// interaction lists need no vector-friendly layout: a list is node ids (and
// the particles of opened leaves, copied once per group as floats). Each
// source is then loaded once per group, and the two registers' chains
// overlap: ~3% faster than 8 targets at a time (same results: each target's
// sums are the same operations in the same order).
constexpr std::size_t kChunk = 16;
// Targets per group (one walk): kGroup consecutive particles of the
// Morton order, not a tree leaf, so that every chunk but the last one is
// full (leaves hold anything from 1 to leaf_size particles: a third of the
// lanes went unused). On the 3000-particle disk at theta = 0.5, groups of
// 16 are ~6% faster and more accurate (median 1.8e-5, p99 2.6e-4) than
// groups = leaves of <= 32 (2.4e-5, 3.1e-4): the larger box of a 16-run
// makes the group criterion more conservative. 8 is faster still but less
// accurate (2.9e-5, 4.1e-4).
constexpr std::uint32_t kGroup = 16;
static_assert(kGroup % kChunk == 0, "a group is whole chunks");
// Cells whose far-field sum is kept in float (see accumulate_cells).
constexpr std::size_t kCellBlock = 32;

// Per-thread interaction lists of one group.
struct Scratch {
  std::vector<std::uint32_t> cells;   // accepted cells (node ids), walk order
  std::vector<std::uint32_t> ranges;  // opened leaves: [begin, end) pairs, merged
  std::vector<float> nx, ny, nm, nr;  // their particles, single precision (see accumulate_near)
  std::vector<float> czx, czy;        // accepted cells' centres from the group origin, scaled
  std::vector<float> bux, buy, bri;   // one block's u and 1/r (see accumulate_cells)
  std::int64_t cell_terms = 0, pair_terms = 0;  // interactions evaluated
  void resize(std::size_t particles, std::size_t nodes) {
    cells.resize(nodes);
    ranges.resize(2 * particles);
    for (auto* v : {&nx, &ny, &nm, &nr}) v->resize(particles);
    for (auto* v : {&czx, &czy}) v->resize(nodes);
    for (auto* v : {&bux, &buy, &bri}) v->resize(kCellBlock * kChunk);
  }
};

}  // namespace rubble::barnes_hut

namespace rubble {

struct GravityTree::Impl {
  using Node = barnes_hut::Node;
  using NodeHot = barnes_hut::NodeHot;
  using Scratch = barnes_hut::Scratch;

  std::size_t capacity = 0;  // particles the buffers hold
  int leaf_size = 32;
  int expansion_order = 4;  // multipole expansion order
  GravityTreeStats stats;

  // Sort buffers (capacity).
  std::vector<std::uint64_t> particle_key;    // by particle index
  std::vector<std::uint64_t> keys, keys_tmp;  // in sorted order
  std::vector<std::uint32_t> order, order_tmp;
  std::size_t sorted_n = 0;           // particles `order` sorts (0: none yet)
  std::vector<std::uint32_t> counts;  // (kRadixSize)
  // Particles in sorted order (capacity + kChunk: a group's last chunk of
  // targets may read past the end; those lanes are never stored).
  std::vector<double> sx, sy, sm, sr;
  std::vector<float> smf, srf;  // mass and radius rounded to float (the near field)
  // Nodes as built (2 capacity, ids with gaps: see build()).
  std::vector<Node> nodes;
  // Their traversal copies, dense ids (2 capacity).
  std::vector<NodeHot> hot;
  std::vector<float> rec;  // cell records, kRecord per node (scaled, see to_units)
  // The far field's units: lengths in lambda (the side of the box of the
  // centres), masses in M_total; accelerations come out in M_total /
  // lambda^2 (times G).
  double lambda = 1, inv_lambda = 1, mass_unit = 1;
  std::uint32_t node_count = 0, leaf_count = 0;
  std::uint32_t particles = 0;  // of the current call
  // Interaction lists, one per thread.
  std::vector<Scratch> scratch;

  void reserve(std::size_t n) {
    if (n <= capacity) return;
    capacity = n;
    for (auto* v : {&particle_key, &keys, &keys_tmp}) v->resize(n);
    for (auto* v : {&order, &order_tmp}) v->resize(n);
    counts.resize(barnes_hut::kRadixSize);
    for (auto* v : {&sx, &sy, &sm, &sr}) v->assign(n + barnes_hut::kChunk, 0.0);
    for (auto* v : {&smf, &srf}) v->assign(n + barnes_hut::kChunk, 0.0f);
    nodes.resize(2 * n);
    hot.resize(2 * n);
    rec.assign(2 * n * barnes_hut::kRecord, 0.0f);
    for (auto& s : scratch) s.resize(n, 2 * n);
  }
  void reserve_threads(int threads) {
    const auto t = static_cast<std::size_t>(threads);
    if (scratch.size() >= t) return;
    scratch.resize(t);
    for (auto& s : scratch) s.resize(capacity, 2 * capacity);
  }

  void sort(const GravityInput& in, std::size_t n);
  bool insertion_sort(std::size_t n);
  void radix_sort(std::size_t n);
  void build(std::uint32_t node, std::uint32_t begin, std::uint32_t end, double theta,
             std::uint32_t region);
  void compact();
  void finish_node(Node& nd, double theta) const;
  void walk(std::uint32_t begin, std::uint32_t end, Scratch& s, std::size_t& n_ranges,
            std::size_t& n_cells, std::size_t& n_particles) const;
  template <int Order>
  void evaluate(double g, std::span<double> ax, std::span<double> ay, GravitySlice slice);
  // evaluate<expansion_order>: every thread of a team, no closing barrier.
  void evaluate_groups(double g, std::span<double> ax, std::span<double> ay, GravitySlice slice);
  // Targets and near sources to the positions of `in` (a slice between
  // builds: the tree's cells stay).
  void move_targets(const GravityInput& in) {
    for (std::size_t k = 0; k < particles; ++k) {
      sx[k] = in.x[order[k]];
      sy[k] = in.y[order[k]];
    }
  }
  void gather_stats();  // stats' totals from the threads' scratch
  bool built = false;   // the tree matches `particles` (sort and build ran)
};

}  // namespace rubble
