// plot.cpp — 2D plots as pixel-space draw lists.
#include "rubble/render/plot.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "rubble/error.hpp"
#include "rubble/render/layers.hpp"
#include "rubble/render/text.hpp"

namespace rubble::render {

namespace {

// Data-to-pixel mapping of one axis.
struct AxisMap {
  double lo = 0, hi = 1;
  bool log = false;
  double p0 = 0, p1 = 1;  // pixel of lo and of hi
  double operator()(double v) const {
    const double t = log ? (std::log10(v) - std::log10(lo)) / (std::log10(hi) - std::log10(lo))
                         : (v - lo) / (hi - lo);
    return p0 + t * (p1 - p0);
  }
  bool usable(double v) const { return std::isfinite(v) && (!log || v > 0); }
};

// The axis range: explicit bounds, else the data range, padded by 4% (in
// log10 for log axes); a degenerate range is widened.
AxisMap axis_range(const Axis& axis, const std::vector<const std::vector<double>*>& data,
                   const char* which) {
  double lo = INFINITY, hi = -INFINITY;
  for (const auto* v : data)
    for (double d : *v)
      if (std::isfinite(d) && (!axis.log || d > 0)) lo = std::min(lo, d), hi = std::max(hi, d);
  AxisMap m;
  m.log = axis.log;
  if (!(lo <= hi)) {
    if (!axis.lo || !axis.hi)
      throw Error(std::string("plot: the ") + which + " axis has no " +
                  (axis.log ? "positive " : "") + "finite data and no explicit range");
    lo = *axis.lo, hi = *axis.hi;
  }
  if (axis.log) {
    double a = std::log10(lo), b = std::log10(hi);
    if (b - a < 1e-9) a -= 0.5, b += 0.5;
    const double pad = 0.04 * (b - a);
    lo = std::pow(10.0, a - pad), hi = std::pow(10.0, b + pad);
  } else {
    if (hi - lo < 1e-300 * std::max(1.0, std::fabs(hi))) {
      const double w = lo != 0 ? 0.5 * std::fabs(lo) : 0.5;
      lo -= w, hi += w;
    }
    const double pad = 0.04 * (hi - lo);
    lo -= pad, hi += pad;
  }
  if (axis.lo) lo = *axis.lo;
  if (axis.hi) hi = *axis.hi;
  if (!(hi > lo) || (axis.log && !(lo > 0)))
    throw Error(std::string("plot: the ") + which + " axis range [" + tick_label(lo) + ", " +
                tick_label(hi) + "] is unusable" + (axis.log ? " on a log scale" : ""));
  m.lo = lo, m.hi = hi;
  return m;
}

// Liang-Barsky clipping of a segment to the rectangle; false if outside.
bool clip(double& x0, double& y0, double& x1, double& y1, double left, double top, double right,
          double bottom) {
  double t0 = 0, t1 = 1;
  const double dx = x1 - x0, dy = y1 - y0;
  const std::array<double, 4> p = {-dx, dx, -dy, dy};
  const std::array<double, 4> q = {x0 - left, right - x0, y0 - top, bottom - y0};
  for (int k = 0; k < 4; ++k) {
    if (p[k] == 0) {
      if (q[k] < 0) return false;
      continue;
    }
    const double r = q[k] / p[k];
    if (p[k] < 0) {
      if (r > t1) return false;
      t0 = std::max(t0, r);
    } else {
      if (r < t0) return false;
      t1 = std::min(t1, r);
    }
  }
  const double ax = x0 + t0 * dx, ay = y0 + t0 * dy;
  x1 = x0 + t1 * dx, y1 = y0 + t1 * dy;
  x0 = ax, y0 = ay;
  return true;
}

// Superscript digits for log-axis tick labels ("10⁻³").
std::string power_of_ten_label(int k) {
  static const std::array<const char*, 10> kSup = {
      "\xe2\x81\xb0", "\xc2\xb9",     "\xc2\xb2",     "\xc2\xb3",     "\xe2\x81\xb4",
      "\xe2\x81\xb5", "\xe2\x81\xb6", "\xe2\x81\xb7", "\xe2\x81\xb8", "\xe2\x81\xb9"};
  if (k == 0) return "1";
  if (k == 1) return "10";
  std::string out = "10";
  if (k < 0) out += "\xe2\x81\xbb";  // superscript minus
  const std::string digits = std::to_string(std::abs(k));
  for (char d : digits) out += kSup[std::size_t(d - '0')];
  return out;
}

std::string axis_tick_label(double v, bool log) {
  if (log) {
    const double e = std::log10(v);
    const double r = std::round(e);
    if (std::fabs(e - r) < 1e-9) return power_of_ten_label(int(r));
  }
  return tick_label(v);
}

}  // namespace

Rgba series_color(int k) {
  static constexpr std::array<Rgba, 10> kTab10{{
      {0.122f, 0.467f, 0.706f, 1},
      {1.000f, 0.498f, 0.055f, 1},
      {0.173f, 0.627f, 0.173f, 1},
      {0.839f, 0.153f, 0.157f, 1},
      {0.580f, 0.404f, 0.741f, 1},
      {0.549f, 0.337f, 0.294f, 1},
      {0.890f, 0.467f, 0.761f, 1},
      {0.498f, 0.498f, 0.498f, 1},
      {0.737f, 0.741f, 0.133f, 1},
      {0.090f, 0.745f, 0.812f, 1},
  }};
  return kTab10[std::size_t(((k % 10) + 10) % 10)];
}

Series histogram(const std::vector<double>& values, int bins, double lo, double hi, bool log_bins,
                 bool density, const std::string& label) {
  if (bins <= 0 || !(hi > lo) || (log_bins && !(lo > 0)))
    throw Error("histogram: need bins > 0 and lo < hi (lo > 0 for log bins)");
  Series s;
  s.label = label;
  s.style = SeriesStyle::Stairs;
  s.x.resize(std::size_t(bins) + 1);
  for (int k = 0; k <= bins; ++k) {
    const double t = double(k) / bins;
    s.x[std::size_t(k)] = log_bins ? lo * std::pow(hi / lo, t) : lo + t * (hi - lo);
  }
  s.y.assign(std::size_t(bins), 0.0);
  std::size_t total = 0;
  for (double v : values) {
    if (!std::isfinite(v) || v < lo || v > hi) continue;
    const double t = log_bins ? std::log(v / lo) / std::log(hi / lo) : (v - lo) / (hi - lo);
    const auto k = std::min(std::size_t(bins) - 1, std::size_t(std::max(0.0, t * bins)));
    s.y[k] += 1;
    ++total;
  }
  if (density && total > 0)
    for (std::size_t k = 0; k < s.y.size(); ++k) s.y[k] /= double(total) * (s.x[k + 1] - s.x[k]);
  return s;
}

Scene build_plot(const PlotSpec& spec) {
  for (std::size_t k = 0; k < spec.series.size(); ++k) {
    const Series& s = spec.series[k];
    const bool ok = s.style == SeriesStyle::Stairs ? (s.x.size() == s.y.size() + 1 || s.y.empty())
                                                   : s.x.size() == s.y.size();
    if (!ok)
      throw Error("plot: series " + std::to_string(k) + " '" + s.label + "' has " +
                  std::to_string(s.x.size()) + " x and " + std::to_string(s.y.size()) +
                  " y values" +
                  (s.style == SeriesStyle::Stairs ? " (stairs need n+1 x edges)" : ""));
  }
  if (spec.width < 64 || spec.height < 64) throw Error("plot: size below 64x64 pixels");

  std::vector<const std::vector<double>*> xs, ys;
  for (const Series& s : spec.series) xs.push_back(&s.x), ys.push_back(&s.y);
  AxisMap mx = axis_range(spec.x, xs, "x");
  AxisMap my = axis_range(spec.y, ys, "y");

  Font& font = Font::default_font();
  const float fpx = std::max(10.0f, float(spec.height) / 36.0f * float(spec.font_scale));
  const float tick_px = 0.85f * fpx;
  const int tick_size = font_pixel_size(tick_px);
  const auto xt = nice_ticks(mx.lo, mx.hi, mx.log, 6);
  const auto yt = nice_ticks(my.lo, my.hi, my.log, 6);

  // Margins from the text they hold: y tick labels and the rotated y title on
  // the left, x tick labels and title below, the plot title above.
  float ylab_w = 0;
  for (double v : yt)
    ylab_w = std::max(ylab_w, font.measure(axis_tick_label(v, my.log), tick_size).width);
  const float tick_len = 0.4f * fpx;
  const float left =
      0.6f * fpx + (spec.y.label.empty() ? 0 : 1.5f * fpx) + ylab_w + 1.5f * tick_len;
  const float right = float(spec.width) - 1.2f * fpx;
  const float top = spec.title.empty() ? 1.0f * fpx : 2.4f * fpx;
  const float bottom = float(spec.height) - (spec.x.label.empty() ? 2.2f : 3.6f) * fpx;
  mx.p0 = left, mx.p1 = right;
  my.p0 = bottom, my.p1 = top;

  Scene scene;
  scene.width = spec.width;
  scene.height = spec.height;
  scene.background = spec.background;
  DrawList grid{"plot-grid", Space::Pixel, {}, {}, {}, {}};
  DrawList data{"plot-data", Space::Pixel, {}, {}, {}, {}};
  DrawList axes{"plot-axes", Space::Pixel, {}, {}, {}, {}};
  const Rgba fg = spec.foreground;
  const Rgba grid_colour{fg.r * 0.15f + spec.background.r * 0.85f,
                         fg.g * 0.15f + spec.background.g * 0.85f,
                         fg.b * 0.15f + spec.background.b * 0.85f, 1};

  // Ticks, tick labels and light grid lines.
  for (double v : xt) {
    if (v < mx.lo || v > mx.hi) continue;
    const auto p = float(mx(v));
    grid.segments.push_back({p, top, p, bottom, 1, grid_colour, 0, 0});
    axes.segments.push_back({p, bottom, p, bottom + tick_len, 1.5f, fg, 0, 0});
    axes.texts.push_back({p, bottom + tick_len + 0.2f * fpx, axis_tick_label(v, mx.log), tick_px,
                          fg, HAlign::Center, VAlign::Top, false});
  }
  for (double v : yt) {
    if (v < my.lo || v > my.hi) continue;
    const auto p = float(my(v));
    grid.segments.push_back({left, p, right, p, 1, grid_colour, 0, 0});
    axes.segments.push_back({left - tick_len, p, left, p, 1.5f, fg, 0, 0});
    axes.texts.push_back({left - tick_len - 0.25f * fpx, p, axis_tick_label(v, my.log), tick_px, fg,
                          HAlign::Right, VAlign::Middle, false});
  }
  // The axes box.
  axes.segments.push_back({left, top, right, top, 1.5f, fg, 0, 0});
  axes.segments.push_back({right, top, right, bottom, 1.5f, fg, 0, 0});
  axes.segments.push_back({right, bottom, left, bottom, 1.5f, fg, 0, 0});
  axes.segments.push_back({left, bottom, left, top, 1.5f, fg, 0, 0});
  if (!spec.x.label.empty())
    axes.texts.push_back({0.5f * (left + right), float(spec.height) - 0.5f * fpx, spec.x.label, fpx,
                          fg, HAlign::Center, VAlign::Bottom, false});
  if (!spec.y.label.empty())
    axes.texts.push_back({0.6f * fpx + fpx, 0.5f * (top + bottom), spec.y.label, fpx, fg,
                          HAlign::Center, VAlign::Baseline, true});
  if (!spec.title.empty())
    axes.texts.push_back({0.5f * (left + right), 0.8f * fpx, spec.title, 1.1f * fpx, fg,
                          HAlign::Center, VAlign::Top, false});

  // Data, clipped to the axes box. Points outside a log axis's domain break
  // lines; stairs with zero values on a log axis drop to the bottom edge.
  // The dash pattern runs on along a series: `along` is the pixel length
  // drawn so far, including clipped-away parts.
  double along = 0;
  auto add_clipped = [&](double x0, double y0, double x1, double y1, const Series& s) {
    const double ox = x0, oy = y0, len = std::hypot(x1 - x0, y1 - y0);
    if (clip(x0, y0, x1, y1, left, top, right, bottom)) {
      const float dash = s.dashed ? 3 * s.width + 4 : 0, gap = s.dashed ? 2 * s.width + 3 : 0;
      const auto offset = float(along + std::hypot(x0 - ox, y0 - oy));
      data.segments.push_back(
          {float(x0), float(y0), float(x1), float(y1), s.width, s.color, dash, gap, offset});
    }
    along += len;
  };
  auto py = [&](double v) {
    return my.usable(v) ? my(v) : (my.log && v <= 0 ? double(bottom) : NAN);
  };
  for (const Series& s : spec.series) {
    along = 0;
    if (s.style == SeriesStyle::Line) {
      for (std::size_t k = 1; k < s.x.size(); ++k) {
        if (!mx.usable(s.x[k - 1]) || !mx.usable(s.x[k]) || !my.usable(s.y[k - 1]) ||
            !my.usable(s.y[k]))
          continue;
        add_clipped(mx(s.x[k - 1]), my(s.y[k - 1]), mx(s.x[k]), my(s.y[k]), s);
      }
    } else if (s.style == SeriesStyle::Stairs) {
      for (std::size_t k = 0; k < s.y.size(); ++k) {
        if (!mx.usable(s.x[k]) || !mx.usable(s.x[k + 1])) continue;
        const double y = py(s.y[k]);
        if (!std::isfinite(y)) continue;
        add_clipped(mx(s.x[k]), y, mx(s.x[k + 1]), y, s);
        // Vertical riser to the next step.
        if (k + 1 < s.y.size()) {
          const double y2 = py(s.y[k + 1]);
          if (std::isfinite(y2)) add_clipped(mx(s.x[k + 1]), y, mx(s.x[k + 1]), y2, s);
        }
      }
    } else {
      for (std::size_t k = 0; k < s.x.size(); ++k) {
        if (!mx.usable(s.x[k]) || !my.usable(s.y[k])) continue;
        const double x = mx(s.x[k]), y = my(s.y[k]);
        if (x < left || x > right || y < top || y > bottom) continue;
        data.circles.push_back({float(x), float(y), 1.5f * s.width, s.color, {0, 0, 0, 0}, 0});
      }
    }
  }

  // Legend: top-right inside the axes, a sample stroke and the label per
  // labelled series, on a background-coloured box.
  DrawList legend_box{"plot-legend-box", Space::Pixel, {}, {}, {}, {}};
  DrawList legend{"plot-legend", Space::Pixel, {}, {}, {}, {}};
  std::vector<const Series*> labelled;
  for (const Series& s : spec.series)
    if (!s.label.empty()) labelled.push_back(&s);
  if (spec.legend && !labelled.empty()) {
    const int lsize = font_pixel_size(tick_px);
    float wmax = 0;
    for (const Series* s : labelled) wmax = std::max(wmax, font.measure(s->label, lsize).width);
    const float line = 1.4f * fpx, sample_w = 2.0f * fpx, padl = 0.5f * fpx;
    const float bw = padl + sample_w + 0.4f * fpx + wmax + padl;
    const float bh = 2 * padl + line * float(labelled.size());
    const bool at_left = spec.legend_corner == PlotSpec::Corner::TopLeft ||
                         spec.legend_corner == PlotSpec::Corner::BottomLeft;
    const bool at_bottom = spec.legend_corner == PlotSpec::Corner::BottomRight ||
                           spec.legend_corner == PlotSpec::Corner::BottomLeft;
    const float x0 = at_left ? left + 0.5f * fpx : right - 0.5f * fpx - bw, x1 = x0 + bw;
    const float y0 = at_bottom ? bottom - 0.5f * fpx - bh : top + 0.5f * fpx;
    // The box goes in its own list: inside one list triangles are drawn after
    // segments and would hide the sample strokes.
    add_rect(legend_box, x0, y0, x1, y0 + bh, spec.background);
    legend_box.segments.push_back({x0, y0, x1, y0, 1, grid_colour, 0, 0});
    legend_box.segments.push_back({x1, y0, x1, y0 + bh, 1, grid_colour, 0, 0});
    legend_box.segments.push_back({x1, y0 + bh, x0, y0 + bh, 1, grid_colour, 0, 0});
    legend_box.segments.push_back({x0, y0 + bh, x0, y0, 1, grid_colour, 0, 0});
    for (std::size_t k = 0; k < labelled.size(); ++k) {
      const Series& s = *labelled[k];
      const float yc = y0 + padl + line * (float(k) + 0.5f);
      if (s.style == SeriesStyle::Points) {
        legend.circles.push_back(
            {x0 + padl + 0.5f * sample_w, yc, 1.5f * s.width, s.color, {0, 0, 0, 0}, 0});
      } else {
        const float dash = s.dashed ? 3 * s.width + 4 : 0, gap = s.dashed ? 2 * s.width + 3 : 0;
        legend.segments.push_back(
            {x0 + padl, yc, x0 + padl + sample_w, yc, s.width, s.color, dash, gap});
      }
      legend.texts.push_back({x0 + padl + sample_w + 0.4f * fpx, yc, s.label, tick_px, fg,
                              HAlign::Left, VAlign::Middle, false});
    }
  }

  scene.lists.push_back(std::move(grid));
  scene.lists.push_back(std::move(data));
  scene.lists.push_back(std::move(axes));
  scene.lists.push_back(std::move(legend_box));
  scene.lists.push_back(std::move(legend));
  return scene;
}

}  // namespace rubble::render
