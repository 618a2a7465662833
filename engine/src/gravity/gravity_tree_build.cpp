// gravity_tree_build.cpp — stages 1-4 of the Barnes-Hut tree (see
// gravity_tree_impl.hpp): Morton keys, the sort by (key, index), the gather,
// the recursive build with its multipole moments, and the dense traversal
// copies.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "gravity/gravity_tree_impl.hpp"
#include "morton.hpp"

namespace rubble {

using namespace barnes_hut;  // NOLINT: the tree's own types, in its own files

// Stages 1-3: Morton keys, the sort by (key, index), gather. Serial: splitting
// keys and gather between threads gained ~2% on a quiet machine and cost a
// lot on a loaded one (every barrier waits for a descheduled thread).
void GravityTree::Impl::sort(const GravityInput& in, std::size_t n) {
  // All centres coincident: every key is 0, and any length unit works.
  const morton::Frame frame = morton::frame_of(in.x.first(n), in.y.first(n));
  lambda = frame.side > 0 ? frame.side : 1.0;
  inv_lambda = 1 / lambda;
  const auto count = static_cast<long>(n);
  for (std::size_t i = 0; i < n; ++i) particle_key[i] = morton::key(frame, in.x[i], in.y[i]);
  // The order is the unique one sorted by (key, index), however it is
  // found. Between two calls of a run the particles move by a tiny fraction
  // of their size, so the previous call's order is nearly sorted and an
  // insertion sort from it costs ~N; a shuffle beyond the budget (an
  // aggregate in pieces, other particles) falls back to the radix sort.
  if (!(sorted_n == n && insertion_sort(n))) {
    radix_sort(n);
    stats.radix_sorted = true;
  }
  sorted_n = n;
  for (std::size_t k = 0; k < n; ++k) keys[k] = particle_key[order[k]];
  for (long lk = 0; lk < count; ++lk) {
    const auto k = static_cast<std::size_t>(lk);
    const std::uint32_t i = order[k];
    sx[k] = in.x[i];
    sy[k] = in.y[i];
    sm[k] = in.mass[i];
    sr[k] = in.radius[i];
    smf[k] = static_cast<float>(in.mass[i]);
    srf[k] = static_cast<float>(in.radius[i]);
  }
}

// Sorts `order` (the previous call's order, a permutation of 0..n-1) by
// (key, index) in place; false, with `order` in any state, when that takes
// more than kInsertionBudget * n moves.
bool GravityTree::Impl::insertion_sort(std::size_t n) {
  constexpr std::size_t kInsertionBudget = 2;
  const std::uint64_t* key = particle_key.data();
  std::uint32_t* o = order.data();
  std::size_t moves = 0;
  const std::size_t budget = kInsertionBudget * n;
  for (std::size_t k = 1; k < n; ++k) {
    const std::uint32_t v = o[k];
    const std::uint64_t kv = key[v];
    std::size_t j = k;
    // Shift the larger ones (key, then index) up by one.
    while (j > 0 && (key[o[j - 1]] > kv || (key[o[j - 1]] == kv && o[j - 1] > v))) {
      o[j] = o[j - 1];
      --j;
      if (++moves > budget) return false;
    }
    o[j] = v;
  }
  return true;
}

// Stable LSD radix sort of the keys, kRadixBits per pass, starting from
// index order (so ties stay in index order); passes whose digit is the same
// for every key are skipped.
void GravityTree::Impl::radix_sort(std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    keys[i] = particle_key[i];
    order[i] = static_cast<std::uint32_t>(i);
  }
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

// Stage 4: builds the subtree of `node` over sorted particles [begin, end).
// Node ids come from `region`, a block of 2 (end - begin) - 2 ids that only
// this subtree uses (a subtree of m particles has at most 2m - 1 nodes):
// its children first, contiguous in Morton order, then one block per child.
// Ids are thus a function of the tree alone, whichever thread builds which
// subtree, and large subtrees are built as OpenMP tasks. The ids have gaps;
// compact() renumbers the nodes densely for the traversal.
void GravityTree::Impl::build(std::uint32_t node, std::uint32_t begin, std::uint32_t end,
                              double theta, std::uint32_t region) {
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
    // The small loops here and in the shift below are unrolled (#pragma GCC
    // unroll): the moment indices become constants and the moments stay in
    // registers, instead of a chain of loads and stores through the array
    // at each term. The same arithmetic; the build ran 2x faster (a tree
    // call 8% faster on one thread at N = 3000).
    Complex mu[kMoments] = {};
    for (std::uint32_t k = begin; k < end; ++k) {
      const Complex w{sx[k] - nd.cx, sy[k] - nd.cy};
      const double rho = w.re * w.re + w.im * w.im;
      Complex wp[5];
      wp[0] = {sm[k], 0};
#pragma GCC unroll 5
      for (int e = 1; e <= 4; ++e) wp[e] = wp[e - 1] * w;
#pragma GCC unroll 5
      for (int a = 0; a <= 4; ++a) {
        double rb = 1;
#pragma GCC unroll 5
        for (int b = 0; b <= std::min(a, 4 - a); ++b) {
          Complex& dst = mu[moment_index(a, b)];
          dst.re += rb * wp[a - b].re;
          dst.im += rb * wp[a - b].im;
          rb *= rho;
        }
      }
    }
    std::copy(std::begin(mu), std::end(mu), nd.mu);
    finish_node(nd, theta);
    return;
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
  const std::uint32_t first = region;
  std::uint32_t child = first, block = region + n_children;
  // Subtrees of at least kTaskParticles particles are tasks (they are only
  // deferred inside a parallel region with more than one thread).
  constexpr std::uint32_t kTaskParticles = 256;
  for (int c = 0; c < 4; ++c) {
    const std::uint32_t b = bounds[c], e = bounds[c + 1];
    if (e == b) continue;
    if (e - b >= kTaskParticles) {
#pragma omp task default(none) firstprivate(child, b, e, theta, block)
      build(child, b, e, theta, block);
    } else {
      build(child, b, e, theta, block);
    }
    ++child;
    block += 2 * (e - b) - 2;
  }
#pragma omp taskwait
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
  // The child's dipole terms (i + j = 1) vanish about its centre of mass
  // (what is stored there is rounding) and are skipped.
  constexpr double kBinomial[5][5] = {
      {1, 0, 0, 0, 0}, {1, 1, 0, 0, 0}, {1, 2, 1, 0, 0}, {1, 3, 3, 1, 0}, {1, 4, 6, 4, 1}};
  Complex mu[kMoments] = {};
  for (std::uint32_t c = first; c < first + n_children; ++c) {
    const Node& ch = nodes[c];
    const Complex t{ch.cx - p.cx, ch.cy - p.cy};
    Complex tp[5], tq[5];  // t^e, conj(t)^e
    tp[0] = tq[0] = {1, 0};
#pragma GCC unroll 5
    for (int e = 1; e <= 4; ++e) {
      tp[e] = tp[e - 1] * t;
      tq[e] = tq[e - 1] * conj(t);
    }
    Complex tpq[5][5], cm[5][5];  // t^u conj(t)^v; the child's mu_ij for all i, j
#pragma GCC unroll 5
    for (int u = 0; u <= 4; ++u) {
#pragma GCC unroll 5
      for (int v = 0; u + v <= 4; ++v) {
        tpq[u][v] = tp[u] * tq[v];
        cm[u][v] = u >= v ? ch.mu[moment_index(u, v)] : conj(ch.mu[moment_index(v, u)]);
      }
    }
#pragma GCC unroll 5
    for (int a = 0; a <= 4; ++a) {
#pragma GCC unroll 5
      for (int b = 0; b <= std::min(a, 4 - a); ++b) {
        Complex sum{};
#pragma GCC unroll 5
        for (int i = 0; i <= a; ++i) {
#pragma GCC unroll 5
          for (int j = 0; j <= b; ++j) {
            if (i + j == 1) continue;
            const Complex v = tpq[a - i][b - j] * cm[i][j];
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
}

// Stage 4b: the traversal copies (hot, rec) of the nodes in the order a
// serial depth-first build with contiguous children would number them
// (dense ids, siblings adjacent, the root first); counts nodes and leaves
// and finds the depth for stats().
void GravityTree::Impl::compact() {
  struct Item {
    std::uint32_t old_id, new_id;
    int depth;
  };
  Item stack[kStackSize];
  int top = 0;
  stack[top++] = {0, 0, 0};
  std::uint32_t next = 1;
  mass_unit = nodes[0].mu[0].re > 0 ? nodes[0].mu[0].re : 1.0;
  node_count = 0;
  leaf_count = 0;
  while (top > 0) {
    const Item it = stack[--top];
    const Node& nd = nodes[it.old_id];
    const std::uint32_t first = next;
    next += nd.n_children;
    hot[it.new_id] = {nd.cx, nd.cy, nd.open, nd.reach, nd.begin, nd.end, first, nd.n_children};
    float* r = &rec[kRecord * it.new_id];
    for (int f = 0; f < 8; ++f) {
      const Complex& mu = nd.mu[kTerms[f].moment];
      // A_nk = mu_((n+k)/2, (n-k)/2) has the dimension of mass * length^n.
      const double unit = mass_unit * std::pow(lambda, kTerms[f].n) / kTermScale[f];
      r[kTermFields[f].re] = static_cast<float>(mu.re / unit);
      if (kTermFields[f].im >= 0) r[kTermFields[f].im] = static_cast<float>(mu.im / unit);
    }
    ++node_count;
    if (nd.n_children == 0) {
      ++leaf_count;
      stats.depth = std::max(stats.depth, it.depth);
    }
    // Reverse push: children pop in Morton order (only the leaf count and
    // depth see this order; the ids are fixed above).
    for (std::uint32_t k = nd.n_children; k-- > 0;) {
      stack[top++] = {nd.first_child + k, first + k, it.depth + 1};
    }
  }
}

}  // namespace rubble
