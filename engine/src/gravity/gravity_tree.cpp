// gravity_tree.cpp — Barnes-Hut quadtree (see rubble/gravity.hpp).
// Placeholder until the tree lands: falls back to direct summation.
#include <utility>

#include "rubble/gravity.hpp"

namespace rubble {

struct GravityTree::Impl {};
GravityTree::GravityTree() : impl_(new Impl) {}
GravityTree::~GravityTree() { delete impl_; }
GravityTree::GravityTree(GravityTree&& o) noexcept : impl_(o.impl_) { o.impl_ = nullptr; }
GravityTree& GravityTree::operator=(GravityTree&& o) noexcept {
  std::swap(impl_, o.impl_);
  return *this;
}
void GravityTree::reserve(int) {}
void GravityTree::accelerations(const GravityInput& in, double, std::span<double> ax,
                                std::span<double> ay, int threads) {
  gravity_direct(in, ax, ay, threads);
}

}  // namespace rubble
