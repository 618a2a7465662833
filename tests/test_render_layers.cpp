// test_render_layers.cpp — layer building from per-particle data (no GL).
#include "rubble/render/layers.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "rubble/error.hpp"
#include "test_render_fixture.hpp"

namespace rubble::render {
namespace {

using testing::Packing;
using testing::small_options;

const DrawList& list_named(const Scene& s, const std::string& name) {
  for (const DrawList& l : s.lists)
    if (l.name == name) return l;
  throw std::runtime_error("no list " + name);
}

Scene build(const std::vector<std::string>& names, const LayerInputs& in,
            const LayerOptions& o = small_options()) {
  return build_layers(names, in, o);
}

TEST(Catalog, ListsEveryLayerOnce) {
  const auto cat = layer_catalog();
  EXPECT_EQ(cat.size(), 12u);
  for (const char* n : {"stress0", "speed", "stress", "shear12", "shear21", "sliding", "rolling",
                        "scattered", "chains", "velocity", "impact", "sectors"}) {
    EXPECT_EQ(
        std::count_if(cat.begin(), cat.end(), [&](const LayerInfo& l) { return l.name == n; }), 1)
        << n;
    EXPECT_NE(layer_help().find(n), std::string::npos);
  }
}

TEST(Catalog, ParsesListsAndRejectsUnknownNames) {
  EXPECT_EQ(parse_layer_list("stress0, speed,impact"),
            (std::vector<std::string>{"stress0", "speed", "impact"}));
  try {
    parse_layer_list("stress0,sped");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'sped'"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("speed"), std::string::npos);  // lists known names
  }
  EXPECT_THROW(parse_layer_list(" , "), Error);
}

TEST(Helpers, QuantileIsNearestRank) {
  const std::vector<double> v = {9, 1, 8, 2, 7, 3, 6, 4, 5, 10};
  EXPECT_DOUBLE_EQ(quantile(v, 0.5), 5);
  EXPECT_DOUBLE_EQ(quantile(v, 0.7), 7);  // 3 of 10 strictly above: the top 30%
  EXPECT_DOUBLE_EQ(quantile(v, 0.0), 1);
  EXPECT_DOUBLE_EQ(quantile(v, 1.0), 10);
  EXPECT_TRUE(std::isnan(quantile(std::vector<double>{NAN}, 0.5)));
}

TEST(Helpers, ChainMaskIsAboveTheMedianMagnitude) {
  const std::vector<double> s0 = {-1, -50, -3, -80, -2, -60};
  EXPECT_EQ(chain_mask_from_stress0(s0), (std::vector<std::uint8_t>{0, 1, 0, 1, 0, 1}));
}

TEST(Helpers, CoordinationCountsBothEnds) {
  const std::vector<ContactPair> c = {{0, 1, 0}, {1, 2, 0}};
  EXPECT_EQ(coordination_from_contacts(4, c), (std::vector<std::int32_t>{1, 2, 1, 0}));
}

TEST(Helpers, TicksAndLabels) {
  EXPECT_EQ(nice_ticks(0, -100, false), (std::vector<double>{-100, -80, -60, -40, -20, 0}));
  EXPECT_EQ(nice_ticks(0.01, 5, true), (std::vector<double>{0.01, 0.1, 1}));
  EXPECT_EQ(nice_ticks(0, 1, false, 5), (std::vector<double>{0, 0.2, 0.4, 0.6, 0.8, 1}));
  EXPECT_EQ(tick_label(-20), "-20");
  EXPECT_EQ(tick_label(0.01), "0.01");
  EXPECT_EQ(tick_label(1e-5), "1e-05");
  EXPECT_EQ(format_tau(2.92e-3), "\xcf\x84 = 2.92e-03");
}

TEST(Layers, Stress0IsGrayAndClamped) {
  Packing p;
  p.stress0[0] = -1000;  // beyond the range: white
  p.stress0[1] = 0;      // weak: black
  const Scene s = build({"stress0"}, p.inputs());
  const DrawList& l = list_named(s, "stress0");
  ASSERT_EQ(l.circles.size(), p.size());
  EXPECT_EQ(l.circles[0].fill, (Rgba{1, 1, 1, 1}));
  EXPECT_EQ(l.circles[1].fill, (Rgba{0, 0, 0, 1}));
  EXPECT_FLOAT_EQ(l.circles[0].radius, float(p.r[0]));
}

TEST(Layers, SpeedDropsParticlesBelowThreshold) {
  const Packing p;
  LayerOptions o = small_options();
  o.speed_threshold = 0.5;
  const Scene s = build({"speed"}, p.inputs(), o);
  std::size_t fast = 0;
  for (std::size_t i = 0; i < p.size(); ++i) fast += std::hypot(p.vx[i], p.vy[i]) >= 0.5;
  EXPECT_GT(fast, 0u);
  EXPECT_LT(fast, p.size());
  EXPECT_EQ(list_named(s, "speed").circles.size(), fast);
}

TEST(Layers, SpeedUsesTheSpeedUnit) {
  const Packing p;
  LayerInputs in = p.inputs();
  in.v0 = 1e6;  // every u below the default u_th = 0.01
  EXPECT_TRUE(list_named(build({"speed"}, in), "speed").circles.empty());
}

TEST(Layers, ShearDrawsTheTopThirtyPercent) {
  const Packing p;
  const Scene s = build({"shear12", "shear21"}, p.inputs());
  const std::size_t n = p.size();
  // Nearest-rank top 30%: values strictly above the ceil(0.7 n)-th smallest
  // (the mirror-symmetric packing has ties, so count them directly).
  auto top_count = [&](int component) {
    std::vector<double> a(n);
    for (std::size_t i = 0; i < n; ++i) a[i] = std::fabs(p.stress[4 * i + std::size_t(component)]);
    std::vector<double> sorted = a;
    std::sort(sorted.begin(), sorted.end());
    const double cut = sorted[std::size_t(std::ceil(0.7 * double(n))) - 1];
    return std::size_t(std::count_if(a.begin(), a.end(), [&](double v) { return v > cut; }));
  };
  EXPECT_NEAR(double(top_count(1)), 0.3 * double(n), 2);
  EXPECT_EQ(list_named(s, "shear12").circles.size(), top_count(1));
  EXPECT_EQ(list_named(s, "shear21").circles.size(), top_count(2));
  // The largest |sigma12| is at the yellow end.
  std::size_t imax = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (std::fabs(p.stress[4 * i + 1]) > std::fabs(p.stress[4 * imax + 1])) imax = i;
  const auto& c = list_named(s, "shear12").circles;
  const auto it = std::find_if(c.begin(), c.end(), [&](const Circle& k) {
    return k.x == float(p.x[imax]) && k.y == float(p.y[imax]);
  });
  ASSERT_NE(it, c.end());
  EXPECT_EQ(it->fill, sample(Colormap::PurpleYellow, 1));
}

TEST(Layers, FailureSegmentsFollowFlags) {
  const Packing p;
  std::size_t sliding = 0, rolling = 0;
  for (const auto& c : p.contacts)
    sliding += (c.flags & kContactSliding) != 0, rolling += (c.flags & kContactRolling) != 0;
  ASSERT_GT(sliding, 0u);
  ASSERT_GT(rolling, 0u);
  const Scene s = build({"sliding", "rolling"}, p.inputs());
  EXPECT_EQ(list_named(s, "sliding").segments.size(), sliding);
  EXPECT_EQ(list_named(s, "rolling").segments.size(), rolling);
  EXPECT_NE(list_named(s, "sliding").segments[0].color, list_named(s, "rolling").segments[0].color);
}

TEST(Layers, ScatteredAndChains) {
  const Packing p;
  LayerInputs in = p.inputs();
  const Scene s = build({"chains", "scattered"}, in);
  EXPECT_EQ(list_named(s, "scattered").circles.size(), 3u);  // the fixture detaches three
  // Above the (nearest-rank) median of |Tr(sigma0)|.
  std::vector<double> a;
  for (double v : p.stress0) a.push_back(std::fabs(v));
  std::vector<double> sorted = a;
  std::sort(sorted.begin(), sorted.end());
  const double median = sorted[std::size_t(std::ceil(0.5 * double(a.size()))) - 1];
  const auto above =
      std::size_t(std::count_if(a.begin(), a.end(), [&](double v) { return v > median; }));
  EXPECT_NEAR(double(above), 0.5 * double(p.size()), 2);
  EXPECT_EQ(list_named(s, "chains").circles.size(), above);
  // Without coordination numbers they are counted from the contacts.
  in.coordination = {};
  EXPECT_EQ(list_named(build({"scattered"}, in), "scattered").circles.size(), 3u);
}

TEST(Layers, VelocityArrowsScaleWithSpeed) {
  const Packing p;
  LayerOptions o = small_options();
  o.velocity_scale = 2;  // world units per unit u
  const Scene s = build({"velocity"}, p.inputs(), o);
  const DrawList& l = list_named(s, "velocity");
  ASSERT_FALSE(l.segments.empty());
  EXPECT_EQ(l.segments.size(), l.triangles.size());
  // The longest arrow (tip minus shaft start) is velocity_scale * u_max.
  double umax = 0;
  for (std::size_t i = 0; i < p.size(); ++i) umax = std::max(umax, std::hypot(p.vx[i], p.vy[i]));
  double longest = 0;
  for (std::size_t k = 0; k < l.triangles.size(); ++k)
    longest = std::max(longest, double(std::hypot(l.triangles[k].x[0] - l.segments[k].x0,
                                                  l.triangles[k].y[0] - l.segments[k].y0)));
  // Float coordinates: 1e-4 of a length ~10.
  EXPECT_NEAR(longest, 2 * umax, 1e-4);
}

TEST(Layers, ImpactAndSectors) {
  const Packing p;
  const Scene s = build({"impact", "sectors"}, p.inputs());
  const DrawList& imp = list_named(s, "impact");
  // Halo + ring, halo arrow + dashed arrow.
  EXPECT_EQ(imp.circles.size(), 2u);
  ASSERT_EQ(imp.segments.size(), 2u);
  EXPECT_GT(imp.segments[1].dash, 0);
  // The arrow points toward the origin (impact direction -x_p).
  const auto& seg = imp.segments[1];
  const double dot = (seg.x1 - seg.x0) * -p.x[std::size_t(p.impacted)] +
                     (seg.y1 - seg.y0) * -p.y[std::size_t(p.impacted)];
  EXPECT_GT(dot, 0);
  const DrawList& sec = list_named(s, "sectors");
  EXPECT_EQ(sec.segments.size(), 8u);
  ASSERT_EQ(sec.texts.size(), 8u);
  // Sector 1 lies anticlockwise of the impact direction: its label's angle
  // from the centre is theta0 + 22.5 deg.
  const double cx = p.x[std::size_t(p.impacted)], cy = p.y[std::size_t(p.impacted)];
  const double theta0 = std::atan2(-cy, -cx);
  const double a1 = std::atan2(sec.texts[0].y - cy, sec.texts[0].x - cx);
  EXPECT_NEAR(std::remainder(a1 - theta0, 2 * M_PI), M_PI / 8, 1e-5);
  EXPECT_EQ(sec.texts[0].text, "1");
  EXPECT_EQ(sec.texts[7].text, "8");
}

TEST(Layers, OverlayHasColourBarsAndTimeLabel) {
  const Packing p;
  const Scene s = build({"stress0", "speed", "sliding"}, p.inputs());
  const DrawList& o = s.lists.back();
  EXPECT_EQ(o.name, "overlay");
  EXPECT_EQ(o.space, Space::Pixel);
  int titles = 0;
  bool tau = false;
  for (const Text& t : o.texts) {
    titles += t.text == "u" || t.text == "Tr(\xcf\x83\xe2\x82\x80)";
    tau = tau || t.text == "\xcf\x84 = 2.92e-03";
  }
  EXPECT_EQ(titles, 2);  // two colour layers, two bars
  EXPECT_TRUE(tau);
  // The lists keep the requested order, overlay last.
  ASSERT_EQ(s.lists.size(), 4u);
  EXPECT_EQ(s.lists[0].name, "stress0");
  EXPECT_EQ(s.lists[2].name, "sliding");
}

TEST(Layers, CameraFitsTheParticles) {
  const Packing p;
  const Scene s = build({"stress0"}, p.inputs());
  for (std::size_t i = 0; i < p.size(); ++i) {
    double px = 0, py = 0;
    world_to_pixel(s.camera, s.width, s.height, p.x[i], p.y[i], px, py);
    const double rp = p.r[i] * s.camera.pixels_per_unit;
    EXPECT_GE(px - rp, 0);
    EXPECT_LE(px + rp, s.width);
    EXPECT_GE(py - rp, 0);
    EXPECT_LE(py + rp, s.height);
  }
}

TEST(Layers, MissingInputsAndBadLengthsThrow) {
  const Packing p;
  LayerInputs in = p.inputs();
  in.stress0 = {};
  in.chain = {};
  try {
    build({"stress0"}, in);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("layer 'stress0' needs"), std::string::npos);
  }
  EXPECT_THROW(build({"chains"}, in), Error);
  in = p.inputs();
  in.vx = in.vx.subspan(1);
  try {
    build({"stress0"}, in);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'vx'"), std::string::npos);
  }
  in = p.inputs();
  in.impact = ImpactMark{int(p.size()), 1, 0};
  EXPECT_THROW(build({"impact"}, in), Error);
  in = p.inputs();
  std::vector<ContactPair> bad = {{0, 100000, kContactSliding}};
  in.contacts = bad;
  EXPECT_THROW(build({"sliding"}, in), Error);
}

}  // namespace
}  // namespace rubble::render
