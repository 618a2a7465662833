// gravity_tree.cpp — Barnes-Hut quadtree (see rubble/gravity.hpp): the
// public API. The tree's data and its stages: gravity_tree_impl.hpp,
// gravity_tree_build.cpp (stages 1-4), gravity_tree_walk.cpp (stage 5).
#include <omp.h>

#include <cstdint>
#include <string>
#include <utility>

#include "gravity/gravity_tree_impl.hpp"
#include "rubble/error.hpp"
#include "rubble/gravity.hpp"

namespace rubble {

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

bool GravityTree::built_for(int n) const {
  return impl_->built && n >= 0 && impl_->particles == static_cast<std::uint32_t>(n);
}

void GravityTree::build(const GravityInput& in, double theta) {
  const std::size_t n = in.x.size();
  if (in.y.size() != n || in.mass.size() != n || in.radius.size() != n) {
    throw Error("GravityTree::build: x, y, mass, radius differ in size");
  }
  if (!(theta > 0) || theta > 1.5) {
    throw Error("GravityTree::build: theta = " + std::to_string(theta) + ": must be in (0, 1.5]");
  }
  if (n > UINT32_MAX / 2) throw Error("GravityTree::build: too many particles");
  Impl& t = *impl_;
  t.built = false;
  if (n == 0) return;
  t.reserve(n);
  t.particles = static_cast<std::uint32_t>(n);
  t.sort(in, n);
  t.build(0, 0, static_cast<std::uint32_t>(n), theta, 1);
  t.compact();
  t.built = true;
}

namespace {

void check_call(const GravityInput& in, double theta, std::span<double> ax, std::span<double> ay,
                int threads, GravitySlice slice) {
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
  if (slice.count < 1 || slice.begin < 0 || slice.end <= slice.begin || slice.end > slice.count) {
    throw Error("GravityTree::accelerations: slice [" + std::to_string(slice.begin) + ", " +
                std::to_string(slice.end) + ") of " + std::to_string(slice.count) +
                ": needs 0 <= begin < end <= count");
  }
  if (n > UINT32_MAX / 2) throw Error("GravityTree::accelerations: too many particles");
}

}  // namespace

// Every thread of the team: the groups of the slice, no closing barrier.
void GravityTree::Impl::evaluate_groups(double g, std::span<double> ax, std::span<double> ay,
                                        GravitySlice slice) {
  switch (expansion_order) {
    case 2:
      evaluate<2>(g, ax, ay, slice);
      break;
    case 3:
      evaluate<3>(g, ax, ay, slice);
      break;
    default:
      evaluate<4>(g, ax, ay, slice);
      break;
  }
}

void GravityTree::Impl::gather_stats() {
  stats.nodes = static_cast<int>(node_count);
  stats.leaves = static_cast<int>(leaf_count);
  for (const auto& s : scratch) {
    stats.cell_interactions += s.cell_terms;
    stats.pair_interactions += s.pair_terms;
  }
}

void GravityTree::accelerations(const GravityInput& in, double theta, std::span<double> ax,
                                std::span<double> ay, int threads, GravitySideWork side,
                                GravitySlice slice) {
  check_call(in, theta, ax, ay, threads, slice);
  const std::size_t n = in.x.size();
  Impl& t = *impl_;
  if (!slice.build && !(n > 0 && t.built && t.particles == n)) {
    throw Error("GravityTree::accelerations: a slice without build needs a tree of " +
                std::to_string(n) + " particles built before");
  }
  t.stats = {};
  if (n == 0) {
    t.built = false;
    if (side.fn != nullptr) side.fn(side.context);
    return;
  }
  t.reserve(n);
  t.reserve_threads(threads);

  t.particles = static_cast<std::uint32_t>(n);
  if (slice.build) t.built = true;  // below, on thread 0
  for (auto& s : t.scratch) s.cell_terms = s.pair_terms = 0;
  const double g = in.gravitational_constant;
  // One parallel region for all stages, with one barrier inside: on a
  // loaded machine each synchronisation point can wait for a descheduled
  // thread for a whole time slice.
#pragma omp parallel num_threads(threads) if (threads > 1)
  {
    // Sort, build and copy on thread 0 (the others run the side work, then
    // pick up the build's tasks at the barrier), then the groups.
    const int nt = omp_get_num_threads();
    if (omp_get_thread_num() == 0) {
      if (slice.build) {
        t.sort(in, n);
        t.build(0, 0, static_cast<std::uint32_t>(n), theta, 1);
        t.compact();
      } else {
        t.move_targets(in);
      }
      if (side.fn != nullptr && nt == 1) side.fn(side.context);
    } else if (omp_get_thread_num() == 1 && side.fn != nullptr) {
      side.fn(side.context);
    }
#pragma omp barrier
    t.evaluate_groups(g, ax, ay, slice);
  }
  t.gather_stats();
}

void GravityTree::prepare_slice(const GravityInput& in, double theta, std::span<double> ax,
                                std::span<double> ay, int threads, GravitySlice slice) {
  check_call(in, theta, ax, ay, threads, slice);
  const std::size_t n = in.x.size();
  Impl& t = *impl_;
  if (slice.build || !(n > 0 && t.built && t.particles == n)) {
    throw Error("GravityTree::prepare_slice: needs a slice without build of a tree of " +
                std::to_string(n) + " particles built before");
  }
  t.stats = {};
  t.reserve_threads(threads);
  for (auto& s : t.scratch) s.cell_terms = s.pair_terms = 0;
  t.move_targets(in);
}

void GravityTree::evaluate_slice_in_team(const GravityInput& in, std::span<double> ax,
                                         std::span<double> ay, GravitySlice slice) {
  impl_->evaluate_groups(in.gravitational_constant, ax, ay, slice);
}

void GravityTree::finish_slice() {
  impl_->gather_stats();
}

}  // namespace rubble
