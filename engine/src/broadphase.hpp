// broadphase.hpp — candidate pairs from Box2D's dynamic AABB tree.
//
// Each particle owns a fattened AABB (its disk grown by a margin). A proxy is
// re-inserted only when the particle's disk leaves its fat box, so in a
// settled aggregate almost nothing moves and the candidate list is reused.
// The list is a sorted array of (i, j), i < j, holding exactly the pairs
// whose fat boxes overlap: its content and order never depend on the tree's
// internals, only on the fat boxes, which are a deterministic function of the
// trajectory. The tree (float AABBs) is only an accelerator whose queries are
// filtered by the exact double-precision test.
//
// Alongside the list it keeps an index of it by particle (rebuilt only when
// the list changes): the pairs where p is the first member are the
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

  // Moves the proxies of particles that left their fat boxes, inserts new
  // particles (ids >= the previous n) and updates the pair list. Returns the
  // number of proxies (re)inserted.
  int update(const double* x, const double* y, const double* r, int n);
  // The same, given the particles that escaped (ascending ids, found by the
  // caller with escaped() while it moved them); new particles are found here.
  int update_escaped(const double* x, const double* y, const double* r, int n,
                     std::span<const std::int32_t> escaped);

  // Whether particle p's disk (centre x, y, radius r) left its fat box. Only
  // for p below the n of the last update.
  bool escaped(int p, double x, double y, double r) const {
    return x - r < lo_x_[p] || x + r > hi_x_[p] || y - r < lo_y_[p] || y + r > hi_y_[p];
  }
  // Particles that have a proxy (the n of the last update).
  int size() const { return n_; }

  std::span<const Pair> pairs() const { return pairs_; }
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
  // Re-fattens moved_ (and inserts new particles), then rebuilds the pairs.
  int apply_moves(const double* x, const double* y, const double* r, int n);
  void rebuild_index(int n);

  double margin_ = 0;
  b2DynamicTree tree_;
  std::vector<std::int32_t> proxy_;                    // (capacity) tree proxy of each particle
  std::vector<double> lo_x_, lo_y_, hi_x_, hi_y_;      // (capacity) fat boxes
  std::vector<std::uint8_t> moved_flag_;               // (capacity)
  std::vector<std::int32_t> moved_;                    // particles moved this update
  std::vector<std::int32_t> hits_;                     // query scratch
  std::vector<Pair> pairs_, kept_, fresh_;             // sorted pair lists and scratch
  std::vector<std::int32_t> first_of_i_, first_of_j_;  // (capacity + 1) pair index offsets
  std::vector<std::int32_t> pairs_by_j_;               // (pairs) pair ids grouped by j
  std::uint64_t version_ = 0;                          // see version()
  std::vector<std::int32_t> cursor_;                   // (capacity) index build scratch
  int n_ = 0;                                          // particles with a proxy
};

}  // namespace rubble
