// morton.hpp — 2D Morton (Z-order) keys of points (engine-internal): the
// tree gravity's sort order and the spatial particle numbering of formed
// aggregates (rubble/aggregate.hpp, spatial_order).
#pragma once

#include <algorithm>
#include <cstdint>
#include <span>

namespace rubble::morton {

inline constexpr int kBits = 21;  // per axis: 42-bit keys
inline constexpr std::uint32_t kMax = (1u << kBits) - 1;

// Interleave of two 21-bit integers: x in the even bits, y in the odd bits.
inline std::uint64_t interleave(std::uint32_t ix, std::uint32_t iy) {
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

// Quantises a coordinate to [0, kMax] (scale = kMax / side of the box); the
// clamp also absorbs the rounding at the upper edge of the box.
inline std::uint32_t quantise(double v, double lo, double scale) {
  const double q = (v - lo) * scale;
  if (!(q > 0)) return 0;
  if (q >= static_cast<double>(kMax)) return kMax;
  return static_cast<std::uint32_t>(q);
}

// The quantisation frame of a set of points: the lower corner of their box
// and kMax / (its longer side); scale 0 when all points coincide (every key
// is then 0).
struct Frame {
  double x0 = 0, y0 = 0, side = 0, scale = 0;
};
inline Frame frame_of(std::span<const double> x, std::span<const double> y) {
  if (x.empty()) return {};
  const auto [xmin, xmax] = std::minmax_element(x.begin(), x.end());
  const auto [ymin, ymax] = std::minmax_element(y.begin(), y.end());
  const double side = std::max(*xmax - *xmin, *ymax - *ymin);
  return {*xmin, *ymin, side, side > 0 ? static_cast<double>(kMax) / side : 0.0};
}
// The key of the point (x, y) in a frame.
inline std::uint64_t key(const Frame& f, double x, double y) {
  return interleave(quantise(x, f.x0, f.scale), quantise(y, f.y0, f.scale));
}

}  // namespace rubble::morton
