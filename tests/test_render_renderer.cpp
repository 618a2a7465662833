// test_render_renderer.cpp — the OSMesa renderer: exact pixel checks of the
// primitives, then golden images of every layer, a composite and a
// multi-panel figure.
#include "rubble/render/renderer.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "rubble/error.hpp"
#include "rubble/render/layers.hpp"
#include "test_render_fixture.hpp"

namespace rubble::render {
namespace {

using testing::expect_golden;
using testing::Packing;
using testing::small_options;

Renderer& shared_renderer() {
  static Renderer renderer(320, 240);
  return renderer;
}

Scene pixel_scene(int w, int h) {
  Scene s;
  s.width = w;
  s.height = h;
  s.lists.push_back(DrawList{"test", Space::Pixel, {}, {}, {}, {}});
  return s;
}

TEST(Renderer, ReportsACoreProfileContext) {
  const std::string info = shared_renderer().gl_info();
  EXPECT_NE(info.find("Core Profile"), std::string::npos) << info;
}

TEST(Renderer, ClearsToTheBackground) {
  Scene s = pixel_scene(64, 32);
  s.background = {0.2f, 0.4f, 0.6f, 1};
  const Image& img = shared_renderer().render(s);
  ASSERT_EQ(img.width, 64);
  ASSERT_EQ(img.height, 32);
  // 0.2 * 255 = 51; the clear is exact up to rounding.
  EXPECT_NEAR(img.pixel(10, 10)[0], 51, 1);
  EXPECT_NEAR(img.pixel(10, 10)[1], 102, 1);
  EXPECT_NEAR(img.pixel(10, 10)[2], 153, 1);
  EXPECT_EQ(img.pixel(10, 10)[3], 255);
}

TEST(Renderer, RowZeroIsTheTopOfTheImage) {
  // A disc near the top-left corner in pixel space must land in the top rows
  // of the returned image (no vertical flip left over).
  Scene s = pixel_scene(64, 64);
  s.lists[0].circles.push_back({10, 8, 4, {1, 1, 1, 1}, {0, 0, 0, 0}, 0});
  const Image& img = shared_renderer().render(s);
  EXPECT_EQ(img.pixel(10, 8)[0], 255);
  EXPECT_EQ(img.pixel(10, 64 - 8)[0], 0);
}

TEST(Renderer, WorldSpaceHasYUp) {
  Scene s;
  s.width = 100, s.height = 100;
  s.camera = {0, 0, 10};  // 10 px per unit, origin at the centre
  DrawList l;
  l.circles.push_back({0, 3, 0.5f, {1, 0, 0, 1}, {0, 0, 0, 0}, 0});
  s.lists.push_back(l);
  const Image& img = shared_renderer().render(s);
  // World y = 3 is 30 px above the centre: pixel row 50 - 30 = 20.
  EXPECT_EQ(img.pixel(50, 20)[0], 255);
  EXPECT_EQ(img.pixel(50, 80)[0], 0);
}

TEST(Renderer, CircleEdgeIsAntiAliased) {
  // A disc of radius 10.5 centred on a pixel centre: pixel centres at
  // distance <= 10 are inside by >= 0.5 px (full), those at distance 10.5
  // are half covered (the analytic ramp is one pixel wide).
  Scene s = pixel_scene(40, 40);
  s.lists[0].circles.push_back({20.5f, 20.5f, 10.5f, {1, 1, 1, 1}, {0, 0, 0, 0}, 0});
  const Image& img = shared_renderer().render(s);
  EXPECT_EQ(img.pixel(20, 20)[0], 255);
  EXPECT_EQ(img.pixel(30, 20)[0], 255);  // distance 10
  EXPECT_EQ(img.pixel(32, 20)[0], 0);    // distance 12
  // Pixel 31 has its centre at 31.5, distance 11: coverage 0 ... and pixel
  // (20 + 10.5 = 31.0) edge: check a diagonal partially covered pixel.
  const int partial = img.pixel(27, 27)[0];  // distance 7.07 * sqrt2 = 9.9: full
  EXPECT_EQ(partial, 255);
  int levels = 0;
  for (int x = 0; x < 40; ++x) {
    const int v = img.pixel(x, 13)[0];
    if (v > 0 && v < 255) ++levels;
  }
  EXPECT_GE(levels, 2) << "no intermediate coverage on the edge";
}

TEST(Renderer, OutlineRingAndTransparentFill) {
  Scene s = pixel_scene(60, 60);
  s.background = {0, 0, 1, 1};
  s.lists[0].circles.push_back({30, 30, 20, {0, 0, 0, 0}, {1, 1, 0, 1}, 4});
  const Image& img = shared_renderer().render(s);
  // Centre shows the blue background; the ring (radius 16..20) is yellow.
  EXPECT_EQ(img.pixel(30, 30)[2], 255);
  EXPECT_EQ(img.pixel(30, 30)[0], 0);
  const std::uint8_t* ring = img.pixel(30 + 18, 30);
  EXPECT_EQ(ring[0], 255);
  EXPECT_EQ(ring[1], 255);
  EXPECT_EQ(ring[2], 0);
}

TEST(Renderer, DashedSegmentHasGaps) {
  Scene s = pixel_scene(100, 20);
  s.lists[0].segments.push_back({0, 10, 100, 10, 4, {1, 1, 1, 1}, 10, 10});
  const Image& img = shared_renderer().render(s);
  // Dashes on [0, 10], [20, 30], ...; gaps in between.
  EXPECT_EQ(img.pixel(5, 10)[0], 255);
  EXPECT_EQ(img.pixel(15, 10)[0], 0);
  EXPECT_EQ(img.pixel(25, 10)[0], 255);
  EXPECT_EQ(img.pixel(25, 15)[0], 0);  // beyond the half width
}

TEST(Renderer, ListsCompositeInOrderWithAlpha) {
  Scene s = pixel_scene(20, 20);
  s.lists[0].circles.push_back({10, 10, 8, {1, 0, 0, 1}, {0, 0, 0, 0}, 0});
  DrawList top{"top", Space::Pixel, {}, {}, {}, {}};
  top.circles.push_back({10, 10, 8, {0, 0, 1, 0.5f}, {0, 0, 0, 0}, 0});
  s.lists.push_back(top);
  const Image& img = shared_renderer().render(s);
  // Half blue over red: (127.5, 0, 127.5).
  EXPECT_NEAR(img.pixel(10, 10)[0], 128, 1);
  EXPECT_NEAR(img.pixel(10, 10)[2], 128, 1);
}

TEST(Renderer, DrawsText) {
  Scene s = pixel_scene(120, 40);
  s.lists[0].texts.push_back({60,
                              20,
                              "Tr(\xcf\x83\xe2\x82\x80) = 42",
                              18,
                              {1, 1, 1, 1},
                              HAlign::Center,
                              VAlign::Middle,
                              false});
  const Image& img = shared_renderer().render(s);
  int lit = 0, minx = 999, maxx = -1;
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 120; ++x)
      if (img.pixel(x, y)[0] > 128) ++lit, minx = std::min(minx, x), maxx = std::max(maxx, x);
  EXPECT_GT(lit, 60);
  // Centred: the ink's left and right margins agree within a few pixels.
  EXPECT_NEAR(minx, 119 - maxx, 4);
}

TEST(Renderer, RejectsBadSizes) {
  Scene s = pixel_scene(0, 10);
  EXPECT_THROW(shared_renderer().render(s), Error);
}

// Golden images of each layer alone on the fixture packing, then composites.
class LayerGolden : public ::testing::TestWithParam<std::string> {};

TEST_P(LayerGolden, MatchesGolden) {
  const Packing p;
  const LayerInputs in = p.inputs();
  LayerOptions o = small_options();
  const std::vector<std::string> names = {GetParam()};
  const Scene scene = build_layers(names, in, o);
  expect_golden(shared_renderer().render(scene), "layer_" + GetParam());
}

INSTANTIATE_TEST_SUITE_P(EachLayer, LayerGolden,
                         ::testing::Values("stress0", "speed", "stress", "shear12", "shear21",
                                           "sliding", "rolling", "chains", "scattered", "velocity",
                                           "impact", "sectors"));

TEST(Golden, SpeedOverStress0WithImpact) {
  const Packing p;
  const std::vector<std::string> names = {"stress0", "speed", "impact"};
  expect_golden(shared_renderer().render(build_layers(names, p.inputs(), small_options())),
                "composite_speed");
}

TEST(Golden, FailuresAndScatteredOverChains) {
  const Packing p;
  const std::vector<std::string> names = {"stress0", "chains", "scattered", "sliding", "rolling"};
  expect_golden(shared_renderer().render(build_layers(names, p.inputs(), small_options())),
                "composite_failures");
}

TEST(Golden, VelocityArrowsWithSectors) {
  const Packing p;
  const std::vector<std::string> names = {"stress0", "velocity", "sectors", "impact"};
  LayerOptions o = small_options();
  o.colorbars = false;
  expect_golden(shared_renderer().render(build_layers(names, p.inputs(), o)), "composite_sectors");
}

TEST(Golden, TwoByThreePanels) {
  // The paper's stress/failure figure layout: Tr(sigma), |sigma12|,
  // |sigma21|, sliding, rolling, scattered, each 160x120.
  const Packing p;
  const std::vector<std::vector<std::string>> stacks = {{"stress"},
                                                        {"stress0", "shear12"},
                                                        {"stress0", "shear21"},
                                                        {"stress0", "sliding"},
                                                        {"stress0", "rolling"},
                                                        {"scattered"}};
  const char* labels[] = {"(a)", "(b)", "(c)", "(d)", "(e)", "(f)"};
  std::vector<Image> panels;
  Renderer& r = shared_renderer();
  for (std::size_t k = 0; k < stacks.size(); ++k) {
    LayerOptions o;
    o.width = 160, o.height = 120;
    o.title = labels[k];
    o.time_label = false;
    o.colorbars = false;
    panels.push_back(r.render(build_layers(stacks[k], p.inputs(), o)));
  }
  const Image fig = tile_images(panels, 3, 4, {0.1f, 0.1f, 0.1f, 1});
  EXPECT_EQ(fig.width, 3 * 160 + 4 * 4);
  EXPECT_EQ(fig.height, 2 * 120 + 3 * 4);
  expect_golden(fig, "panels_2x3");
}

}  // namespace
}  // namespace rubble::render
