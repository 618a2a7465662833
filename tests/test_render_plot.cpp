// test_render_plot.cpp — plot building (axes, log ticks, stairs, legend) and
// golden images of a line plot with log axes and a log-scale histogram.
#include "rubble/render/plot.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "rubble/error.hpp"
#include "rubble/render/renderer.hpp"
#include "test_render_fixture.hpp"

namespace rubble::render {
namespace {

using testing::expect_golden;

const DrawList& list_named(const Scene& s, const std::string& name) {
  for (const DrawList& l : s.lists)
    if (l.name == name) return l;
  throw std::runtime_error("no list " + name);
}

PlotSpec d_of_tau() {
  // D(tau) shaped curves: a rise and a plateau, for 3 impact cases.
  PlotSpec p;
  p.title = "D(\xcf\x84)";
  p.x.label = "\xcf\x84";
  p.y.label = "D / R_g";
  p.legend_corner = PlotSpec::Corner::BottomRight;
  p.width = 480, p.height = 320;
  const char* names[] = {"case b", "case c", "case d"};
  for (int k = 0; k < 3; ++k) {
    Series s;
    s.label = names[k];
    s.color = series_color(k);
    s.dashed = k == 2;
    for (int i = 0; i <= 60; ++i) {
      const double tau = 1e-4 * i;
      s.x.push_back(tau);
      s.y.push_back((0.6 - 0.15 * k) * (1 - std::exp(-tau / (1.2e-3 * (k + 1)))));
    }
    p.series.push_back(s);
  }
  return p;
}

PlotSpec tr_histogram() {
  // An exponential tail on a log y axis: a straight line in the plot.
  std::vector<double> v;
  for (int i = 1; i <= 4000; ++i) v.push_back(-20 * std::log(double(i) / 4001));
  PlotSpec p;
  p.x.label = "|Tr(\xcf\x83\xe2\x82\x80)|";
  p.y.label = "probability density";
  p.y.log = true;
  p.width = 480, p.height = 320;
  Series h = histogram(v, 30, 0, 150, false, true, "bi-disperse");
  h.color = series_color(3);
  p.series.push_back(h);
  return p;
}

TEST(Plot, HistogramCountsAndDensity) {
  const std::vector<double> v = {0.5, 1.5, 1.6, 2.5, 9.0, NAN};
  const Series c = histogram(v, 3, 0, 3, false, false, "c");
  ASSERT_EQ(c.x.size(), 4u);
  EXPECT_EQ(c.y, (std::vector<double>{1, 2, 1}));  // 9.0 and NaN outside
  const Series d = histogram(v, 3, 0, 3, false, true, "d");
  double integral = 0;
  for (std::size_t k = 0; k < 3; ++k) integral += d.y[k] * (d.x[k + 1] - d.x[k]);
  EXPECT_NEAR(integral, 1, 1e-12);
  const Series l = histogram(v, 2, 0.1, 10, true, false, "l");
  EXPECT_NEAR(l.x[1], 1, 1e-12);  // log bins: the geometric middle
  EXPECT_THROW(histogram(v, 2, 0, 10, true, false, "bad"), Error);
}

TEST(Plot, LogAxisUsesDecadeLabelsAndDropsNonPositive) {
  PlotSpec p;
  p.x.log = true;
  p.y.log = true;
  Series s;
  s.x = {0, 1e-3, 1e-2, 1e-1, 1};
  s.y = {1, 10, 100, -1, 1000};
  p.series.push_back(s);
  const Scene scene = build_plot(p);
  bool has_decade = false;
  for (const Text& t : list_named(scene, "plot-axes").texts)
    has_decade = has_decade || t.text == "10\xe2\x81\xbb\xc2\xb2";  // 10⁻²
  EXPECT_TRUE(has_decade);
  // Only the 1e-3 -> 1e-2 segment has both ends in the log domain.
  EXPECT_EQ(list_named(scene, "plot-data").segments.size(), 1u);
}

TEST(Plot, StairsAndClipping) {
  PlotSpec p;
  Series s;
  s.style = SeriesStyle::Stairs;
  s.x = {0, 1, 2, 3};
  s.y = {1, 3, 2};
  p.series.push_back(s);
  p.y.lo = 0, p.y.hi = 2.5;  // the middle step is clipped at the top
  const Scene scene = build_plot(p);
  const auto& segs = list_named(scene, "plot-data").segments;
  // 3 treads + 2 risers; the clipped tread stays, cut to the box.
  EXPECT_EQ(segs.size(), 4u);  // the middle tread at y = 3 is outside entirely
  for (const Segment& g : segs) {
    EXPECT_GE(std::min(g.y0, g.y1), 0);
  }
}

TEST(Plot, LegendHasLabelledSeriesOnly) {
  PlotSpec p = d_of_tau();
  p.series[1].label.clear();
  const Scene scene = build_plot(p);
  EXPECT_EQ(list_named(scene, "plot-legend").texts.size(), 2u);
}

TEST(Plot, BadSeriesAndRangesThrow) {
  PlotSpec p;
  Series s;
  s.x = {1, 2};
  s.y = {1};
  p.series.push_back(s);
  EXPECT_THROW(build_plot(p), Error);
  p.series[0].y = {-1, -2};
  p.y.log = true;
  EXPECT_THROW(build_plot(p), Error);  // no positive data on a log axis
}

TEST(PlotGolden, DOfTau) {
  Renderer r(480, 320);
  expect_golden(r.render(build_plot(d_of_tau())), "plot_d_of_tau");
}

TEST(PlotGolden, LogHistogram) {
  Renderer r(480, 320);
  expect_golden(r.render(build_plot(tr_histogram())), "plot_histogram");
}

}  // namespace
}  // namespace rubble::render
