// rubble/render/plot.hpp — line, stair and histogram plots as draw lists
// (axes, ticks, labels, legend, log axes), rendered by the same Renderer.
//
// Used for D(tau) (total and per sector), u_w(tau), eta(tau), the
// |Tr(sigma0)| distribution and speed-vs-distance stair plots.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "rubble/render/scene.hpp"

namespace rubble::render {

enum class SeriesStyle {
  Line,    // polyline through (x[k], y[k]); non-finite points break the line
  Stairs,  // step function: x holds n+1 bin edges, y the n values (matplotlib's stairs)
  Points,  // a dot per point
};

struct Series {
  std::string label;  // legend entry; empty = not in the legend
  std::vector<double> x, y;
  Rgba color{0.12f, 0.47f, 0.71f, 1};
  SeriesStyle style = SeriesStyle::Line;
  float width = 2;  // pixels
  bool dashed = false;
};

struct Axis {
  std::string label;
  bool log = false;              // values <= 0 are not drawn on a log axis
  std::optional<double> lo, hi;  // default: the data's range (padded)
};

struct PlotSpec {
  std::string title;
  Axis x, y;
  std::vector<Series> series;
  bool legend = true;
  enum class Corner { TopRight, TopLeft, BottomRight, BottomLeft } legend_corner = Corner::TopRight;
  int width = 960, height = 640;
  Rgba background{1, 1, 1, 1};
  Rgba foreground{0, 0, 0, 1};  // axes, ticks and text
  double font_scale = 1;        // text sizes are height / 36 * font_scale pixels
};

// The categorical colours used for series k (10-colour cycle, tab10).
Rgba series_color(int k);

// A histogram of the finite values in [lo, hi] with `bins` bins (log-spaced
// when log_bins; then lo must be > 0) as a Stairs series. density = true
// divides counts by (total count x bin width), an estimate of the pdf.
Series histogram(const std::vector<double>& values, int bins, double lo, double hi, bool log_bins,
                 bool density, const std::string& label);

// Builds the plot as a scene in pixels. Throws rubble::Error when a series'
// x and y lengths do not fit its style, or an axis range is unusable (e.g. a
// log axis without positive data).
Scene build_plot(const PlotSpec& spec);

}  // namespace rubble::render
