// colormap.cpp — colour maps and scales.
#include "rubble/render/colormap.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace rubble::render {

namespace {

double clamp01(double t) {
  if (!(t > 0)) return 0;  // also NaN
  return t < 1 ? t : 1;
}

// Piecewise-linear interpolation between equally spaced control colours.
template <std::size_t N>
Rgba interpolate(const std::array<std::array<float, 3>, N>& stops, double t) {
  const double s = clamp01(t) * static_cast<double>(N - 1);
  const std::size_t k = std::min(static_cast<std::size_t>(s), N - 2);
  const float f = static_cast<float>(s - static_cast<double>(k));
  const auto& a = stops[k];
  const auto& b = stops[k + 1];
  return {a[0] + (b[0] - a[0]) * f, a[1] + (b[1] - a[1]) * f, a[2] + (b[2] - a[2]) * f, 1.0f};
}

// Rainbow from blue (hue 240 deg) to red (hue 0 deg) at full saturation and
// value, as ParaView's "Blue to Red Rainbow": the hue wheel's corners.
constexpr std::array<std::array<float, 3>, 5> kBlueRed{{
    {0.0f, 0.0f, 1.0f},  // blue
    {0.0f, 1.0f, 1.0f},  // cyan
    {0.0f, 1.0f, 0.0f},  // green
    {1.0f, 1.0f, 0.0f},  // yellow
    {1.0f, 0.0f, 0.0f},  // red
}};

// Samples of matplotlib's "plasma" at t = 0, 1/8, ..., 1 (purple to yellow).
constexpr std::array<std::array<float, 3>, 9> kPurpleYellow{{
    {0.050f, 0.030f, 0.528f},
    {0.254f, 0.014f, 0.615f},
    {0.417f, 0.001f, 0.658f},
    {0.562f, 0.051f, 0.641f},
    {0.692f, 0.165f, 0.565f},
    {0.798f, 0.280f, 0.470f},
    {0.881f, 0.393f, 0.383f},
    {0.949f, 0.517f, 0.295f},
    {0.940f, 0.975f, 0.131f},
}};

}  // namespace

Rgba sample(Colormap map, double t) {
  switch (map) {
    case Colormap::Gray: {
      const auto v = static_cast<float>(clamp01(t));
      return {v, v, v, 1};
    }
    case Colormap::BlueRed:
      return interpolate(kBlueRed, t);
    case Colormap::PurpleYellow:
      return interpolate(kPurpleYellow, t);
  }
  return {};
}

double Scale::operator()(double v) const {
  if (log) {
    const double a = std::log10(std::fabs(lo));
    const double b = std::log10(std::fabs(hi));
    const double m = std::fabs(v) > 0 ? std::log10(std::fabs(v)) : -1e300;
    return b == a ? (m >= b ? 1.0 : 0.0) : clamp01((m - a) / (b - a));
  }
  if (hi == lo) return v >= hi ? 1.0 : 0.0;
  return clamp01((v - lo) / (hi - lo));
}

}  // namespace rubble::render
