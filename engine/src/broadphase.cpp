// broadphase.cpp — see broadphase.hpp.
#include "broadphase.hpp"

#include <algorithm>
#include <cmath>

namespace rubble {

namespace {

bool pair_less(const Broadphase::Pair& a, const Broadphase::Pair& b) {
  return a.i != b.i ? a.i < b.i : a.j < b.j;
}
bool pair_equal(const Broadphase::Pair& a, const Broadphase::Pair& b) {
  return a.i == b.i && a.j == b.j;
}

// Float box that contains the double box [lo, hi] (rounded outward).
b2AABB outward_box(double lo_x, double lo_y, double hi_x, double hi_y) {
  auto down = [](double v) {
    float f = static_cast<float>(v);
    return static_cast<double>(f) > v ? std::nextafter(f, -INFINITY) : f;
  };
  auto up = [](double v) {
    float f = static_cast<float>(v);
    return static_cast<double>(f) < v ? std::nextafter(f, INFINITY) : f;
  };
  b2AABB box;
  box.lowerBound.Set(down(lo_x), down(lo_y));
  box.upperBound.Set(up(hi_x), up(hi_y));
  return box;
}

}  // namespace

void Broadphase::reserve(int capacity) {
  const auto c = static_cast<std::size_t>(capacity);
  proxy_.assign(c, -1);
  lo_x_.assign(c, 0);
  lo_y_.assign(c, 0);
  hi_x_.assign(c, 0);
  hi_y_.assign(c, 0);
  moved_flag_.assign(c, 0);
  anchor_x_.assign(c, 0);
  anchor_y_.assign(c, 0);
  moved_.reserve(c);
  hits_.reserve(256);
  // A dense packing has ~3 contacts and a few near neighbours per particle.
  wide_.reserve(8 * c);
  pairs_.reserve(8 * c);
  kept_.reserve(8 * c);
  fresh_.reserve(8 * c);
  first_of_i_.assign(c + 1, 0);
  first_of_j_.assign(c + 1, 0);
  cursor_.reserve(c);
  pairs_by_j_.reserve(8 * c);
}

void Broadphase::clear() {
  for (int p = 0; p < n_; ++p) {
    if (proxy_[p] >= 0) tree_.DestroyProxy(proxy_[p]);
    proxy_[p] = -1;
  }
  n_ = 0;
  wide_.clear();
  pairs_.clear();
  reach2_ = -1;
  ++version_;
  pairs_by_j_.clear();
  std::fill(first_of_i_.begin(), first_of_i_.end(), 0);
  std::fill(first_of_j_.begin(), first_of_j_.end(), 0);
}

void Broadphase::set_fat_box(int p, double x, double y, double r) {
  const double e = r + margin_;
  lo_x_[p] = x - e;
  lo_y_[p] = y - e;
  hi_x_[p] = x + e;
  hi_y_[p] = y + e;
}

bool Broadphase::QueryCallback(std::int32_t proxy_id) {
  hits_.push_back(
      static_cast<std::int32_t>(reinterpret_cast<std::intptr_t>(tree_.GetUserData(proxy_id))));
  return true;
}

int Broadphase::update(const double* x, const double* y, const double* r, int n) {
  bool any = n != n_ || reach2_ < 0;
  for (int p = 0; p < std::min(n, n_) && !any; ++p) any = escaped(p, x[p], y[p]);
  return any ? rebuild(x, y, r, n) : 0;
}

int Broadphase::update_escaped(const double* x, const double* y, const double* r, int n,
                               std::span<const std::int32_t> escaped) {
  const bool any = n != n_ || reach2_ < 0 || !escaped.empty();
  return any ? rebuild(x, y, r, n) : 0;
}

int Broadphase::rebuild(const double* x, const double* y, const double* r, int n) {
  // The skin, and how far a particle may move before the next rebuild: two
  // particles that each moved by at most half the skin closed a gap by at
  // most the skin (0.49 instead of 0.5: no rounding can let a pair slip).
  const double skin = 0.4 * margin_;
  const double half = 0.5 * skin;
  reach2_ = (0.49 * skin) * (0.49 * skin);
  // 1. The particles whose disk grown by half the skin left its fat box, in
  // ascending order (which keeps every later step deterministic): then two
  // disks closer than the skin have overlapping fat boxes.
  moved_.clear();
  for (int p = 0; p < std::min(n, n_); ++p) {
    const double e = r[p] + half;
    if (x[p] - e < lo_x_[p] || x[p] + e > hi_x_[p] || y[p] - e < lo_y_[p] || y[p] + e > hi_y_[p]) {
      moved_.push_back(p);
    }
  }
  const int moved = apply_moves(x, y, r, n);
  // 2. The near list: the wide pairs with a gap below the skin.
  pairs_.clear();
  for (const Pair& c : wide_) {
    const auto i = static_cast<std::size_t>(c.i), j = static_cast<std::size_t>(c.j);
    const double dx = x[j] - x[i], dy = y[j] - y[i];
    const double reach = r[i] + r[j] + skin;
    if (dx * dx + dy * dy < reach * reach) pairs_.push_back(c);
  }
  std::copy(x, x + n, anchor_x_.begin());
  std::copy(y, y + n, anchor_y_.begin());
  rebuild_index(n);
  return moved;
}

int Broadphase::apply_moves(const double* x, const double* y, const double* r, int n) {
  // 1. Re-fatten the escaped particles' boxes and insert the new particles
  // (ids >= n_, so moved_ stays ascending).
  const int old_n = n_;
  for (int p : moved_) {
    set_fat_box(p, x[p], y[p], r[p]);
    tree_.MoveProxy(proxy_[p], outward_box(lo_x_[p], lo_y_[p], hi_x_[p], hi_y_[p]),
                    b2Vec2(0.0f, 0.0f));
  }
  for (int p = old_n; p < n; ++p) {
    set_fat_box(p, x[p], y[p], r[p]);
    proxy_[p] = tree_.CreateProxy(outward_box(lo_x_[p], lo_y_[p], hi_x_[p], hi_y_[p]),
                                  reinterpret_cast<void*>(static_cast<std::intptr_t>(p)));
    moved_.push_back(p);
  }
  n_ = n;
  if (moved_.empty()) return 0;
  for (int p : moved_) moved_flag_[p] = 1;

  // 2. New candidates: what each moved box overlaps now (exact double test).
  fresh_.clear();
  for (int p : moved_) {
    hits_.clear();
    tree_.Query(this, outward_box(lo_x_[p], lo_y_[p], hi_x_[p], hi_y_[p]));
    for (int q : hits_) {
      if (q == p || !fat_overlap(p, q)) continue;
      fresh_.push_back(p < q ? Pair{p, q} : Pair{q, p});
    }
  }
  std::sort(fresh_.begin(), fresh_.end(), pair_less);
  fresh_.erase(std::unique(fresh_.begin(), fresh_.end(), pair_equal), fresh_.end());

  // 3. Old candidates survive unless one side moved (then `fresh_` already has
  // them if they still overlap).
  kept_.clear();
  for (const Pair& c : wide_) {
    if (!moved_flag_[c.i] && !moved_flag_[c.j]) kept_.push_back(c);
  }
  for (int p : moved_) moved_flag_[p] = 0;

  // 4. Merge the two sorted, disjoint lists.
  wide_.resize(kept_.size() + fresh_.size());
  std::merge(kept_.begin(), kept_.end(), fresh_.begin(), fresh_.end(), wide_.begin(), pair_less);
  return static_cast<int>(moved_.size());
}

void Broadphase::rebuild_index(int n) {
  ++version_;
  // Counting sort of the pair ids by each member; a stable pass in pair
  // order keeps each particle's pairs_by_j() range ascending.
  const auto un = static_cast<std::size_t>(n);
  std::fill(first_of_i_.begin(), first_of_i_.begin() + n + 1, 0);
  std::fill(first_of_j_.begin(), first_of_j_.begin() + n + 1, 0);
  for (const Pair& c : pairs_) {
    ++first_of_i_[static_cast<std::size_t>(c.i) + 1];
    ++first_of_j_[static_cast<std::size_t>(c.j) + 1];
  }
  for (std::size_t p = 0; p < un; ++p) {
    first_of_i_[p + 1] += first_of_i_[p];
    first_of_j_[p + 1] += first_of_j_[p];
  }
  pairs_by_j_.resize(pairs_.size());
  cursor_.assign(first_of_j_.begin(), first_of_j_.begin() + n);
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    const auto j = static_cast<std::size_t>(pairs_[k].j);
    pairs_by_j_[static_cast<std::size_t>(cursor_[j]++)] = static_cast<std::int32_t>(k);
  }
}

}  // namespace rubble
