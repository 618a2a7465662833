// broadphase.hpp — candidate pairs from Box2D's dynamic AABB tree, kept in
// two levels.
//
// Wide level: each particle owns a fattened AABB (its disk grown by a
// margin). A proxy is re-inserted only when the particle leaves its fat box,
// so in a settled aggregate almost nothing moves in the tree. The wide list
// holds exactly the pairs whose fat boxes overlap.
//
// Near level (pairs()): the wide pairs whose gap was below a skin (0.4
// margins) when the list was last built, from which no particle has since
// moved by more than half the skin: then no pair outside it can touch. It
// is rebuilt when one has (escaped()), from the wide list, which is brought
// up to date first (a particle whose disk grown by half the skin left its fat
// box is re-fattened, so that every pair with a gap below the skin is wide).
// The near list is what the contact stage loops over: ~26% fewer pairs
// than the wide one on the shipped N = 3000 aggregate (6583 -> ~4900).
//
// Both lists are sorted arrays of (i, j), i < j, whose content and order
// never depend on the tree's internals, only on the fat boxes and the
// positions at the rebuilds, which are deterministic functions of the
// trajectory. The tree (float AABBs) is only an accelerator whose queries
// are filtered by the exact double-precision test. And since a pair that
// does not touch contributes nothing, the forces are the same bits for any
// margin or skin.
//
// Alongside the near list it keeps an index of it by particle (rebuilt only
// when the list changes): the pairs where p is the first member are the
// contiguous range [first_of_i(p), first_of_i(p + 1)), and the pairs where p
// is the second member are listed, in ascending pair order, at
// [first_of_j(p), first_of_j(p + 1)) of pairs_by_j(). This lets the force
// accumulation run per particle (in parallel) in exactly the serial order.
#pragma once

#include <box2d/b2_dynamic_tree.h>

#include <cstdint>
#include <span>
#include <vector>

namespace rubble {

class Broadphase {
 public:
  struct Pair {
    std::int32_t i, j;
  };

  void reserve(int capacity);
  double margin() const { return margin_; }
  void set_margin(double margin) { margin_ = margin; }
  // Forgets every proxy (e.g. after a checkpoint load); the next update
  // rebuilds the tree and the pair list from scratch.
  void clear();

  // If a particle escaped (see escaped()) or new particles were added (ids
  // >= the previous n): brings the wide list up to date (moving the proxies
  // of particles that left their fat boxes, inserting the new ones) and
  // rebuilds the near list. Returns the number of proxies (re)inserted.
  int update(const double* x, const double* y, const double* r, int n);
  // The same, given the particles that escaped (ascending ids, found by the
  // caller with escaped() while it moved them; new particles are found here).
  int update_escaped(const double* x, const double* y, const double* r, int n,
                     std::span<const std::int32_t> escaped);

  // Whether particle p (now at x, y) moved by more than half the skin since
  // the near list was built. Only for p below the n of the last update.
  bool escaped(int p, double x, double y) const {
    const double dx = x - anchor_x_[p], dy = y - anchor_y_[p];
    return dx * dx + dy * dy > reach2_;
  }
  // escaped() as data, for a loop that tests many particles inline: p
  // escaped iff p < n and (x - anchor_x[p])^2 + (y - anchor_y[p])^2 > reach2.
  // The anchors hold reserve()'s capacity entries (those from n on: stale).
  struct EscapeTest {
    const double* anchor_x;
    const double* anchor_y;
    double reach2;
    int n;
  };
  EscapeTest escape_test() const { return {anchor_x_.data(), anchor_y_.data(), reach2_, n_}; }
  // Particles that have a proxy (the n of the last update).
  int size() const { return n_; }

  // The near list (see above); the wide one, for tests.
  std::span<const Pair> pairs() const { return pairs_; }
  std::span<const Pair> wide_pairs() const { return wide_; }
  // Changes whenever pairs() does (a new list, even if equal): data kept per
  // pair by a caller is valid while the version it was written at is.
  std::uint64_t version() const { return version_; }
  // The index by particle (see above); each offset array has n + 1 entries.
  const std::int32_t* first_of_i() const { return first_of_i_.data(); }
  const std::int32_t* first_of_j() const { return first_of_j_.data(); }
  const std::int32_t* pairs_by_j() const { return pairs_by_j_.data(); }

  // b2DynamicTree query callback (collects hits into hits_).
  bool QueryCallback(std::int32_t proxy_id);

 private:
  bool fat_overlap(int a, int b) const {
    return lo_x_[a] <= hi_x_[b] && lo_x_[b] <= hi_x_[a] && lo_y_[a] <= hi_y_[b] &&
           lo_y_[b] <= hi_y_[a];
  }
  void set_fat_box(int p, double x, double y, double r);
  // Re-fattens moved_ (and inserts new particles), then updates wide_.
  int apply_moves(const double* x, const double* y, const double* r, int n);
  // Brings the wide list up to date, then builds the near list and its index.
  int rebuild(const double* x, const double* y, const double* r, int n);
  void rebuild_index(int n);

  double margin_ = 0;
  b2DynamicTree tree_;
  std::vector<std::int32_t> proxy_;                // (capacity) tree proxy of each particle
  std::vector<double> lo_x_, lo_y_, hi_x_, hi_y_;  // (capacity) fat boxes
  std::vector<std::uint8_t> moved_flag_;           // (capacity)
  std::vector<std::int32_t> moved_;                // particles moved this update
  std::vector<std::int32_t> hits_;                 // query scratch
  std::vector<Pair> wide_, pairs_, kept_, fresh_;  // sorted pair lists and scratch
  std::vector<double> anchor_x_, anchor_y_;        // (capacity) positions at the near build
  double reach2_ = -1;  // squared distance a particle may move before a rebuild (< 0: none built)
  std::vector<std::int32_t> first_of_i_, first_of_j_;  // (capacity + 1) pair index offsets
  std::vector<std::int32_t> pairs_by_j_;               // (pairs) pair ids grouped by j
  std::uint64_t version_ = 0;                          // see version()
  std::vector<std::int32_t> cursor_;                   // (capacity) index build scratch
  int n_ = 0;                                          // particles with a proxy
};

}  // namespace rubble
