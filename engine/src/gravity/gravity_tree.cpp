// gravity_tree.cpp — Barnes-Hut quadtree (see rubble/gravity.hpp).
//
// Each call rebuilds the tree from scratch (for N = 3000 this costs far less
// than the traversal) in five stages:
//   1. bounding box and 42-bit Morton keys of the particle centres;
//   2. stable LSD radix sort of the keys, starting from index order, so
//      equal keys keep their index order: the order is a pure function of
//      the positions (no hashing, no pointer order, no thread dependence);
//   3. particle data gathered in that order (structure of arrays);
//   4. recursive build: a node splits at the first Morton level at which its
//      keys differ (chains of single-child cells are skipped, so there are at
//      most 2N - 1 nodes) unless it holds <= leaf_size particles or all its
//      keys are equal (coincident centres: a bucket leaf, so never infinite
//      recursion); multipole moments are computed for leaves from their
//      particles and shifted to the parents bottom-up;
//   5. traversal per leaf ("group"): one walk of the tree builds the leaf's
//      interaction lists (accepted cells, and the particles of opened
//      leaves), then every particle of the leaf sums them in list order with
//      the lane-split loops of pair_kernel.hpp. A particle's result depends
//      only on its leaf's lists, so it is identical for any thread count and
//      schedule.
// All buffers are sized by reserve() or the first call with a larger N (or
// more threads); later calls do not allocate.
#include <omp.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "gravity/pair_kernel.hpp"
#include "rubble/error.hpp"
#include "rubble/gravity.hpp"

namespace rubble {

using gravity_detail::accumulate_pairs;
using gravity_detail::combine_lanes;
using gravity_detail::kLanes;

namespace {

constexpr int kKeyBits = 21;  // per axis: 42-bit Morton keys
constexpr std::uint32_t kKeyMax = (1u << kKeyBits) - 1;
constexpr int kRadixBits = 11;  // 4 passes cover the 42 key bits
constexpr std::size_t kRadixSize = std::size_t{1} << kRadixBits;
// A node splits at most once per Morton level, so the traversal stack never
// holds more than 3 * kKeyBits + 1 entries.
constexpr int kStackSize = 4 * kKeyBits + 4;

// 2D Morton interleave of two 21-bit integers: x in the even bits, y in the
// odd bits.
std::uint64_t morton2(std::uint32_t ix, std::uint32_t iy) {
  auto spread = [](std::uint32_t v) {
    std::uint64_t x = v & 0x1fffffu;
    x = (x | (x << 16)) & 0x0000ffff0000ffffULL;
    x = (x | (x << 8)) & 0x00ff00ff00ff00ffULL;
    x = (x | (x << 4)) & 0x0f0f0f0f0f0f0f0fULL;
    x = (x | (x << 2)) & 0x3333333333333333ULL;
    x = (x | (x << 1)) & 0x5555555555555555ULL;
    return x;
  };
  return spread(ix) | (spread(iy) << 1);
}

// Quantises a coordinate to [0, kKeyMax]; the clamp also absorbs the
// rounding at the upper edge of the box.
std::uint32_t quantise(double v, double lo, double scale) {
  const double q = (v - lo) * scale;
  if (!(q > 0)) return 0;
  if (q >= static_cast<double>(kKeyMax)) return kKeyMax;
  return static_cast<std::uint32_t>(q);
}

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
// Terms used for each expansion order (terms of degree <= order).
constexpr int terms_for_order(int order) {
  return order >= 4 ? 8 : order == 3 ? 5 : 3;
}
// Real numbers per accepted cell in the interaction list: the real moment
// (M, T, mu_22) counts once, a complex one twice.
constexpr int kCellFields = 2 + 13;  // cx, cy + moment parts

// Per-thread interaction lists of one group (structure of arrays).
struct Scratch {
  std::vector<double> px, py, pm, pr;           // particles of opened leaves
  std::vector<double> cell[kCellFields];        // accepted cells, field-major
  std::int64_t cell_terms = 0, pair_terms = 0;  // interactions evaluated
  void resize(std::size_t particles, std::size_t cells) {
    for (auto* v : {&px, &py, &pm, &pr}) v->resize(particles);
    for (auto& v : cell) v.resize(cells);
  }
};

// Where each term's moment parts sit among the cell fields: the real part
// at field re, the imaginary part at field im (-1 for real moments).
struct FieldOf {
  int re, im;
};
constexpr FieldOf kTermFields[] = {{2, -1}, {3, -1},  {4, 5},   {6, 7},
                                   {8, 9},  {10, -1}, {11, 12}, {13, 14}};

// Acceleration / G of the accepted cells c = 0..n-1 at the target (xi, yi),
// lane-split like accumulate_pairs. a = -grad(phi) term by term, with
//   grad[Re(conj(A) z^k) r^-p] = k A conj(z)^(k-1) r^-p - p Re(conj(A) z^k) r^-(p+2) z,
// p = n + k + 1, collected by powers of 1/r (constants are c_nk p and
// c_nk k):
//   radial R = M/r^3 + (3/4) T/r^5 + (15/4 g22 + 15/8 g31 + 45/64 A40)/r^7
//              + (35/8 g33 + 35/16 g42)/r^9 + (315/64) g44/r^11,
//   g_nk = Re(conj(A_nk) z^k),
//   tangential t = (3/2 A22 conj(z) + 3/8 A31)/r^5
//              + (15/8 A33 conj(z)^2 + 5/8 A42 conj(z))/r^7 + (35/16) A44 conj(z)^3/r^9,
//   a = t - R z.
// Order 2 is the classic monopole + quadrupole.
template <int Order>
void accumulate_cells(double xi, double yi, const Scratch& s, std::size_t n, double& sx,
                      double& sy) {
  const double* cx = s.cell[0].data();
  const double* cy = s.cell[1].data();
  const double* m0 = s.cell[2].data();   // M
  const double* m11 = s.cell[3].data();  // T = mu_11
  const double* r20 = s.cell[4].data();  // A22 = mu_20
  const double* i20 = s.cell[5].data();
  const double* r21 = s.cell[6].data();  // A31 = mu_21
  const double* i21 = s.cell[7].data();
  const double* r30 = s.cell[8].data();  // A33 = mu_30
  const double* i30 = s.cell[9].data();
  const double* m22 = s.cell[10].data();  // A40 = mu_22
  const double* r31 = s.cell[11].data();  // A42 = mu_31
  const double* i31 = s.cell[12].data();
  const double* r40 = s.cell[13].data();  // A44 = mu_40
  const double* i40 = s.cell[14].data();
  double ax[kLanes] = {}, ay[kLanes] = {};
  auto term = [&](std::size_t j, std::size_t lane) {
    const double zx = xi - cx[j], zy = yi - cy[j];
    const double r2 = zx * zx + zy * zy;
    const double ri = 1.0 / std::sqrt(r2);
    const double i2 = ri * ri;
    const double i3 = i2 * ri;
    // z^2
    const double z2x = zx * zx - zy * zy, z2y = 2 * zx * zy;
    const double g22 = r20[j] * z2x + i20[j] * z2y;
    // Monopole and quadrupole.
    double rad7 = 3.75 * g22;
    double tan5x = 1.5 * (r20[j] * zx + i20[j] * zy);
    double tan5y = 1.5 * (i20[j] * zx - r20[j] * zy);
    double rad9 = 0, rad11 = 0, tan7x = 0, tan7y = 0, tan9x = 0, tan9y = 0;
    if constexpr (Order >= 3) {
      const double z3x = z2x * zx - z2y * zy, z3y = z2x * zy + z2y * zx;
      const double g31 = r21[j] * zx + i21[j] * zy;
      const double g33 = r30[j] * z3x + i30[j] * z3y;
      rad7 += 1.875 * g31;
      rad9 += 4.375 * g33;
      tan5x += 0.375 * r21[j];
      tan5y += 0.375 * i21[j];
      // A33 conj(z^2)
      tan7x += 1.875 * (r30[j] * z2x + i30[j] * z2y);
      tan7y += 1.875 * (i30[j] * z2x - r30[j] * z2y);
      if constexpr (Order >= 4) {
        const double z4x = z3x * zx - z3y * zy, z4y = z3x * zy + z3y * zx;
        const double g42 = r31[j] * z2x + i31[j] * z2y;
        const double g44 = r40[j] * z4x + i40[j] * z4y;
        rad7 += 0.703125 * m22[j];
        rad9 += 2.1875 * g42;
        rad11 = 4.921875 * g44;
        // A42 conj(z), A44 conj(z^3)
        tan7x += 0.625 * (r31[j] * zx + i31[j] * zy);
        tan7y += 0.625 * (i31[j] * zx - r31[j] * zy);
        tan9x = 2.1875 * (r40[j] * z3x + i40[j] * z3y);
        tan9y = 2.1875 * (i40[j] * z3x - r40[j] * z3y);
      }
    }
    // Horner in 1/r^2.
    const double radial =
        i3 * (m0[j] + i2 * (0.75 * m11[j] + i2 * (rad7 + i2 * (rad9 + i2 * rad11))));
    const double i5 = i3 * i2;
    const double tx = i5 * (tan5x + i2 * (tan7x + i2 * tan9x));
    const double ty = i5 * (tan5y + i2 * (tan7y + i2 * tan9y));
    ax[lane] += tx - radial * zx;
    ay[lane] += ty - radial * zy;
  };
  std::size_t j = 0;
  for (; j + kLanes <= n; j += kLanes) {
#pragma omp simd
    for (std::size_t k = 0; k < kLanes; ++k) term(j + k, k);
  }
  for (std::size_t k = 0; j < n; ++j, ++k) term(j, k);
  sx += combine_lanes(ax);
  sy += combine_lanes(ay);
}

}  // namespace

struct GravityTree::Impl {
  std::size_t capacity = 0;  // particles the buffers hold
  int leaf_size = 32;
  int expansion_order = 4;  // multipole expansion order
  GravityTreeStats stats;

  // Sort buffers (capacity).
  std::vector<std::uint64_t> keys, keys_tmp;
  std::vector<std::uint32_t> order, order_tmp;
  std::vector<std::uint32_t> counts;  // (kRadixSize)
  // Particles in sorted order (capacity).
  std::vector<double> sx, sy, sm, sr;
  // Nodes (2 capacity), leaves in Morton order.
  std::vector<Node> nodes;
  std::vector<NodeHot> hot;  // traversal copy of nodes (2 capacity)
  std::vector<std::uint32_t> leaves;
  std::uint32_t node_count = 0, leaf_count = 0;
  // Interaction lists, one per thread.
  std::vector<Scratch> scratch;

  void reserve(std::size_t n) {
    if (n <= capacity) return;
    capacity = n;
    for (auto* v : {&keys, &keys_tmp}) v->resize(n);
    for (auto* v : {&order, &order_tmp}) v->resize(n);
    counts.resize(kRadixSize);
    for (auto* v : {&sx, &sy, &sm, &sr}) v->resize(n);
    nodes.resize(2 * n);
    hot.resize(2 * n);
    leaves.resize(n);
    for (auto& s : scratch) s.resize(n, 2 * n);
  }
  void reserve_threads(int threads) {
    const auto t = static_cast<std::size_t>(threads);
    if (scratch.size() >= t) return;
    scratch.resize(t);
    for (auto& s : scratch) s.resize(capacity, 2 * capacity);
  }

  void sort(const GravityInput& in, std::size_t n);
  std::uint32_t build(std::uint32_t node, std::uint32_t begin, std::uint32_t end, int depth,
                      double theta);
  void finish_node(Node& nd, double theta) const;
  void walk(std::uint32_t group, Scratch& s, std::size_t& n_particles, std::size_t& n_cells) const;
  template <int Order>
  void evaluate(double g, std::span<double> ax, std::span<double> ay, int threads);
};

// Stages 1-3: Morton keys, stable radix sort, gather.
void GravityTree::Impl::sort(const GravityInput& in, std::size_t n) {
  double xmin = in.x[0], xmax = in.x[0], ymin = in.y[0], ymax = in.y[0];
  for (std::size_t i = 1; i < n; ++i) {
    xmin = std::min(xmin, in.x[i]);
    xmax = std::max(xmax, in.x[i]);
    ymin = std::min(ymin, in.y[i]);
    ymax = std::max(ymax, in.y[i]);
  }
  const double side = std::max(xmax - xmin, ymax - ymin);
  // All centres coincident: any scale works, every key is 0.
  const double scale = side > 0 ? static_cast<double>(kKeyMax) / side : 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    keys[i] = morton2(quantise(in.x[i], xmin, scale), quantise(in.y[i], ymin, scale));
    order[i] = static_cast<std::uint32_t>(i);
  }
  // LSD radix sort, kRadixBits per pass; passes whose digit is the same for
  // every key are skipped. Each pass is stable, so ties stay in index order.
  std::uint64_t all_or = 0, all_and = ~std::uint64_t{0};
  for (std::size_t i = 0; i < n; ++i) {
    all_or |= keys[i];
    all_and &= keys[i];
  }
  for (int shift = 0; shift < 2 * kKeyBits; shift += kRadixBits) {
    const std::uint64_t mask = (kRadixSize - 1) << shift;
    if (((all_or ^ all_and) & mask) == 0) continue;
    std::fill(counts.begin(), counts.end(), 0u);
    for (std::size_t i = 0; i < n; ++i) ++counts[(keys[i] >> shift) & (kRadixSize - 1)];
    std::uint32_t sum = 0;
    for (auto& c : counts) sum += std::exchange(c, sum);
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t slot = counts[(keys[i] >> shift) & (kRadixSize - 1)]++;
      keys_tmp[slot] = keys[i];
      order_tmp[slot] = order[i];
    }
    keys.swap(keys_tmp);
    order.swap(order_tmp);
  }
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t i = order[k];
    sx[k] = in.x[i];
    sy[k] = in.y[i];
    sm[k] = in.mass[i];
    sr[k] = in.radius[i];
  }
}

// Opening data of a finished node. open = l / theta + delta with l the
// longest side of the box of its centres and delta the offset of the centre
// of mass from the box centre (Barnes 1994's guard against a centre of mass
// near a corner); reach bounds the distance from the centre of mass to any
// point of any of its spheres.
void GravityTree::Impl::finish_node(Node& nd, double theta) const {
  const double lx = nd.xmax - nd.xmin, ly = nd.ymax - nd.ymin;
  const double ox = nd.cx - 0.5 * (nd.xmin + nd.xmax), oy = nd.cy - 0.5 * (nd.ymin + nd.ymax);
  const double delta = std::sqrt(ox * ox + oy * oy);
  nd.open = std::max(lx, ly) / theta + delta;
  nd.reach = delta + 0.5 * std::sqrt(lx * lx + ly * ly) + nd.rmax;
}

// Stage 4: builds the subtree of `node` over sorted particles [begin, end)
// and returns the node count used so far. Children are allocated
// contiguously in Morton order before recursing.
std::uint32_t GravityTree::Impl::build(std::uint32_t node, std::uint32_t begin, std::uint32_t end,
                                       int depth, double theta) {
  Node& nd = nodes[node];
  nd.begin = begin;
  nd.end = end;
  nd.n_children = 0;
  const std::uint64_t diff = keys[begin] ^ keys[end - 1];
  const bool leaf = end - begin <= static_cast<std::uint32_t>(leaf_size) || diff == 0;
  if (leaf) {
    double m = 0, mx = 0, my = 0;
    nd.xmin = nd.xmax = sx[begin];
    nd.ymin = nd.ymax = sy[begin];
    nd.rmax = 0;
    for (std::uint32_t k = begin; k < end; ++k) {
      m += sm[k];
      mx += sm[k] * sx[k];
      my += sm[k] * sy[k];
      nd.xmin = std::min(nd.xmin, sx[k]);
      nd.xmax = std::max(nd.xmax, sx[k]);
      nd.ymin = std::min(nd.ymin, sy[k]);
      nd.ymax = std::max(nd.ymax, sy[k]);
      nd.rmax = std::max(nd.rmax, sr[k]);
    }
    // Massless leaf: any point of the box is a valid expansion centre.
    nd.cx = m > 0 ? mx / m : nd.xmin;
    nd.cy = m > 0 ? my / m : nd.ymin;
    // mu_ab = sum m |w|^(2b) w^(a-b).
    Complex mu[kMoments] = {};
    for (std::uint32_t k = begin; k < end; ++k) {
      const Complex w{sx[k] - nd.cx, sy[k] - nd.cy};
      const double rho = w.re * w.re + w.im * w.im;
      Complex wp[5];
      wp[0] = {sm[k], 0};
      for (int e = 1; e <= 4; ++e) wp[e] = wp[e - 1] * w;
      for (int a = 0; a <= 4; ++a) {
        double rb = 1;
        for (int b = 0; b <= a && a + b <= 4; ++b) {
          Complex& dst = mu[moment_index(a, b)];
          dst.re += rb * wp[a - b].re;
          dst.im += rb * wp[a - b].im;
          rb *= rho;
        }
      }
    }
    std::copy(std::begin(mu), std::end(mu), nd.mu);
    finish_node(nd, theta);
    leaves[leaf_count++] = node;
    stats.depth = std::max(stats.depth, depth);
    return node_count;
  }
  // The highest differing bit pair is the level of this node's split; the
  // 2-bit digit there is non-decreasing over the sorted range.
  const int level = (63 - std::countl_zero(diff)) / 2;
  const int shift = 2 * level;
  std::uint32_t bounds[5];
  bounds[0] = begin;
  for (std::uint64_t digit = 1; digit <= 4; ++digit) {
    // First key in the range whose digit is >= `digit` (4 means the end).
    std::uint32_t lo = bounds[digit - 1], hi = end;
    while (lo < hi) {
      const std::uint32_t mid = lo + (hi - lo) / 2;
      if (((keys[mid] >> shift) & 3u) < digit) {
        lo = mid + 1;
      } else {
        hi = mid;
      }
    }
    bounds[digit] = lo;
  }
  std::uint32_t n_children = 0;
  for (int c = 0; c < 4; ++c) n_children += bounds[c + 1] > bounds[c] ? 1u : 0u;
  const std::uint32_t first = node_count;
  node_count += n_children;
  std::uint32_t child = first;
  for (int c = 0; c < 4; ++c) {
    if (bounds[c + 1] > bounds[c]) build(child++, bounds[c], bounds[c + 1], depth + 1, theta);
  }
  // Moments of the children (nodes[] does not reallocate: sized by reserve).
  Node& p = nodes[node];
  p.first_child = first;
  p.n_children = n_children;
  double m = 0, mx = 0, my = 0;
  const Node& c0 = nodes[first];
  p.xmin = c0.xmin;
  p.xmax = c0.xmax;
  p.ymin = c0.ymin;
  p.ymax = c0.ymax;
  p.rmax = 0;
  for (std::uint32_t c = first; c < first + n_children; ++c) {
    const Node& ch = nodes[c];
    const double cm = ch.mu[0].re;
    m += cm;
    mx += cm * ch.cx;
    my += cm * ch.cy;
    p.xmin = std::min(p.xmin, ch.xmin);
    p.xmax = std::max(p.xmax, ch.xmax);
    p.ymin = std::min(p.ymin, ch.ymin);
    p.ymax = std::max(p.ymax, ch.ymax);
    p.rmax = std::max(p.rmax, ch.rmax);
  }
  p.cx = m > 0 ? mx / m : p.xmin;
  p.cy = m > 0 ? my / m : p.ymin;
  // Shift each child's moments from its centre of mass to the parent's:
  // with w = q + t (t = child centre - parent centre),
  //   mu'_ab = sum_{i<=a, j<=b} C(a,i) C(b,j) t^(a-i) conj(t)^(b-j) mu_ij.
  constexpr double kBinomial[5][5] = {
      {1, 0, 0, 0, 0}, {1, 1, 0, 0, 0}, {1, 2, 1, 0, 0}, {1, 3, 3, 1, 0}, {1, 4, 6, 4, 1}};
  Complex mu[kMoments] = {};
  for (std::uint32_t c = first; c < first + n_children; ++c) {
    const Node& ch = nodes[c];
    const Complex t{ch.cx - p.cx, ch.cy - p.cy};
    Complex tp[5], tq[5];  // t^e, conj(t)^e
    tp[0] = tq[0] = {1, 0};
    for (int e = 1; e <= 4; ++e) {
      tp[e] = tp[e - 1] * t;
      tq[e] = tq[e - 1] * conj(t);
    }
    auto child_mu = [&](int i, int j) {
      return i >= j ? ch.mu[moment_index(i, j)] : conj(ch.mu[moment_index(j, i)]);
    };
    for (int a = 0; a <= 4; ++a) {
      for (int b = 0; b <= a && a + b <= 4; ++b) {
        Complex sum{};
        for (int i = 0; i <= a; ++i) {
          for (int j = 0; j <= b; ++j) {
            const Complex v = tp[a - i] * tq[b - j] * child_mu(i, j);
            const double coeff = kBinomial[a][i] * kBinomial[b][j];
            sum.re += coeff * v.re;
            sum.im += coeff * v.im;
          }
        }
        Complex& dst = mu[moment_index(a, b)];
        dst.re += sum.re;
        dst.im += sum.im;
      }
    }
  }
  std::copy(std::begin(mu), std::end(mu), p.mu);
  finish_node(p, theta);
  return node_count;
}

// Stage 5a: the interaction lists of one group (a leaf). A cell is accepted
// when the distance d from its centre of mass to the group's box exceeds
// both its opening distance (so the criterion holds for every particle of
// the group) and its reach plus the group's largest radius (so no accepted
// sphere can overlap a target, and a cell never accepts a group inside
// it). Everything else is opened; opened leaves contribute their particles
// with the exact pair law. Children are visited in Morton order.
void GravityTree::Impl::walk(std::uint32_t group, Scratch& s, std::size_t& n_particles,
                             std::size_t& n_cells) const {
  // The group's box in locals: the list stores below could alias it.
  const double gx0 = nodes[group].xmin, gx1 = nodes[group].xmax;
  const double gy0 = nodes[group].ymin, gy1 = nodes[group].ymax;
  const double grmax = nodes[group].rmax;
  std::uint32_t stack[kStackSize];
  int top = 0;
  stack[top++] = 0;
  n_particles = 0;
  n_cells = 0;
  while (top > 0) {
    const std::uint32_t id = stack[--top];
    const NodeHot& c = hot[id];
    const double dx = std::max({gx0 - c.cx, 0.0, c.cx - gx1});
    const double dy = std::max({gy0 - c.cy, 0.0, c.cy - gy1});
    const double d2 = dx * dx + dy * dy;
    const double need = std::max(c.open, c.reach + grmax);
    if (d2 > need * need) {
      s.cell[0][n_cells] = c.cx;
      s.cell[1][n_cells] = c.cy;
      const Complex* node_mu = nodes[id].mu;
      for (int t = 0; t < 8; ++t) {
        const Complex& mu = node_mu[kTerms[t].moment];
        s.cell[kTermFields[t].re][n_cells] = mu.re;
        if (kTermFields[t].im >= 0) s.cell[kTermFields[t].im][n_cells] = mu.im;
      }
      ++n_cells;
    } else if (c.n_children == 0) {
      for (std::uint32_t k = c.begin; k < c.end; ++k) {
        s.px[n_particles] = sx[k];
        s.py[n_particles] = sy[k];
        s.pm[n_particles] = sm[k];
        s.pr[n_particles] = sr[k];
        ++n_particles;
      }
    } else {
      // Reverse push: children pop in Morton order.
      for (std::uint32_t k = c.n_children; k-- > 0;) stack[top++] = c.first_child + k;
    }
  }
}

// Stage 5b: every group's lists, then its particles' sums.
template <int Order>
void GravityTree::Impl::evaluate(double g, std::span<double> ax, std::span<double> ay,
                                 int threads) {
  const auto groups = static_cast<long>(leaf_count);
  for (auto& s : scratch) s.cell_terms = s.pair_terms = 0;
    // Any schedule gives the same results (each group is self-contained);
    // dynamic balances groups of different cost.
#pragma omp parallel num_threads(threads) if (threads > 1)
  {
    Scratch& s = scratch[static_cast<std::size_t>(omp_get_thread_num())];
#pragma omp for schedule(dynamic, 4)
    for (long gi = 0; gi < groups; ++gi) {
      const std::uint32_t leaf = leaves[static_cast<std::size_t>(gi)];
      const Node& grp = nodes[leaf];
      std::size_t n_particles = 0, n_cells = 0;
      walk(leaf, s, n_particles, n_cells);
      for (std::uint32_t k = grp.begin; k < grp.end; ++k) {
        double cx = 0, cy = 0, px = 0, py = 0;
        accumulate_cells<Order>(sx[k], sy[k], s, n_cells, cx, cy);
        accumulate_pairs(sx[k], sy[k], sr[k], s.px.data(), s.py.data(), s.pm.data(), s.pr.data(),
                         n_particles, px, py);
        const std::uint32_t i = order[k];
        ax[i] = g * (cx + px);
        ay[i] = g * (cy + py);
      }
      const auto members = static_cast<std::int64_t>(grp.end - grp.begin);
      s.cell_terms += members * static_cast<std::int64_t>(n_cells);
      s.pair_terms += members * static_cast<std::int64_t>(n_particles);
    }
  }
}

GravityTree::GravityTree() : impl_(new Impl) {}
GravityTree::~GravityTree() {
  delete impl_;
}
GravityTree::GravityTree(GravityTree&& o) noexcept : impl_(o.impl_) {
  o.impl_ = nullptr;
}
GravityTree& GravityTree::operator=(GravityTree&& o) noexcept {
  std::swap(impl_, o.impl_);
  return *this;
}

void GravityTree::reserve(int n) {
  if (n > 0) impl_->reserve(static_cast<std::size_t>(n));
}

void GravityTree::set_leaf_size(int leaf_size) {
  if (leaf_size < 1 || leaf_size > 1024) {
    throw Error("GravityTree::set_leaf_size(" + std::to_string(leaf_size) +
                "): must be in [1, 1024]");
  }
  impl_->leaf_size = leaf_size;
}

void GravityTree::set_order(int order) {
  if (order < 2 || order > 4) {
    throw Error("GravityTree::set_order(" + std::to_string(order) + "): must be 2, 3 or 4");
  }
  impl_->expansion_order = order;
}

const GravityTreeStats& GravityTree::stats() const {
  return impl_->stats;
}

void GravityTree::accelerations(const GravityInput& in, double theta, std::span<double> ax,
                                std::span<double> ay, int threads) {
  const std::size_t n = in.x.size();
  if (in.y.size() != n || in.mass.size() != n || in.radius.size() != n || ax.size() < n ||
      ay.size() < n) {
    throw Error("GravityTree::accelerations: x, y, mass, radius, ax, ay differ in size");
  }
  if (!(theta > 0) || theta > 1.5) {
    throw Error("GravityTree::accelerations: theta = " + std::to_string(theta) +
                ": must be in (0, 1.5]");
  }
  if (threads < 1) throw Error("GravityTree::accelerations: threads must be >= 1");
  Impl& t = *impl_;
  t.stats = {};
  if (n == 0) return;
  if (n > UINT32_MAX / 2) throw Error("GravityTree::accelerations: too many particles");
  t.reserve(n);
  t.reserve_threads(threads);

  t.sort(in, n);
  t.leaf_count = 0;
  t.node_count = 1;
  t.build(0, 0, static_cast<std::uint32_t>(n), 0, theta);
  for (std::uint32_t k = 0; k < t.node_count; ++k) {
    const Node& nd = t.nodes[k];
    t.hot[k] = {nd.cx, nd.cy, nd.open, nd.reach, nd.begin, nd.end, nd.first_child, nd.n_children};
  }

  const double g = in.gravitational_constant;
  switch (t.expansion_order) {
    case 2:
      t.evaluate<2>(g, ax, ay, threads);
      break;
    case 3:
      t.evaluate<3>(g, ax, ay, threads);
      break;
    default:
      t.evaluate<4>(g, ax, ay, threads);
      break;
  }
  t.stats.nodes = static_cast<int>(t.node_count);
  t.stats.leaves = static_cast<int>(t.leaf_count);
  for (const auto& s : t.scratch) {
    t.stats.cell_interactions += s.cell_terms;
    t.stats.pair_interactions += s.pair_terms;
  }
}

}  // namespace rubble
