// test_render_scene.cpp — camera mapping and draw-list helpers.
#include "rubble/render/scene.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace rubble::render {
namespace {

TEST(Camera, MapsCentreAndYUp) {
  const Camera c{5, 5, 10};
  double px = 0, py = 0;
  world_to_pixel(c, 200, 100, 5, 5, px, py);
  EXPECT_DOUBLE_EQ(px, 100);
  EXPECT_DOUBLE_EQ(py, 50);
  world_to_pixel(c, 200, 100, 6, 7, px, py);
  EXPECT_DOUBLE_EQ(px, 110);
  EXPECT_DOUBLE_EQ(py, 30);  // up in the world is up in the image
}

TEST(Camera, FitKeepsAspectAndCentresInTheRectangle) {
  // A 10 x 4 box into a 200 x 100 image, rectangle = left half.
  const Camera c = fit_camera(0, 0, 10, 4, 200, 100, 0, 0, 100, 100, 0);
  EXPECT_DOUBLE_EQ(c.pixels_per_unit, 10);  // width-limited: 100 px / 10
  double px = 0, py = 0;
  world_to_pixel(c, 200, 100, 5, 2, px, py);
  EXPECT_NEAR(px, 50, 1e-9);
  EXPECT_NEAR(py, 50, 1e-9);
  world_to_pixel(c, 200, 100, 0, 0, px, py);
  EXPECT_NEAR(px, 0, 1e-9);
}

TEST(Camera, FitMarginShrinks) {
  const Camera a = fit_camera(-1, -1, 1, 1, 100, 100, 0, 0, 100, 100, 0);
  const Camera b = fit_camera(-1, -1, 1, 1, 100, 100, 0, 0, 100, 100, 0.25);
  EXPECT_DOUBLE_EQ(a.pixels_per_unit, 50);
  EXPECT_DOUBLE_EQ(b.pixels_per_unit, 50 / 1.5);
}

TEST(DrawList, ArrowHasShaftAndHeadAtTheTip) {
  DrawList l;
  add_arrow(l, 0, 0, 10, 0, 1, 2, 2, {1, 1, 0, 1}, 1, 1);
  ASSERT_EQ(l.segments.size(), 1u);
  ASSERT_EQ(l.triangles.size(), 1u);
  EXPECT_FLOAT_EQ(l.triangles[0].x[0], 10);  // tip
  EXPECT_FLOAT_EQ(l.triangles[0].x[1], 8);   // base at tip - head length
  EXPECT_FLOAT_EQ(std::fabs(l.triangles[0].y[1] - l.triangles[0].y[2]), 2);
  EXPECT_LT(l.segments[0].x1, 10);  // the shaft's round cap stays inside the head
  EXPECT_FLOAT_EQ(l.segments[0].dash, 1);
  // A zero-length arrow adds nothing.
  add_arrow(l, 1, 1, 1, 1, 1, 2, 2, {1, 1, 0, 1});
  EXPECT_EQ(l.segments.size(), 1u);
}

TEST(DrawList, RectDiagonalIsNotAntiAliased) {
  DrawList l;
  add_rect(l, 0, 0, 4, 2, {1, 0, 0, 1}, true);
  ASSERT_EQ(l.triangles.size(), 2u);
  EXPECT_EQ(l.triangles[0].aa_edges, 5);  // edge opposite vertex 1 is the diagonal
  EXPECT_EQ(l.triangles[1].aa_edges, 3);
  add_rect(l, 0, 0, 4, 2, {1, 0, 0, 1}, false);
  EXPECT_EQ(l.triangles[2].aa_edges, 0);
  EXPECT_EQ(l.triangles[3].aa_edges, 0);
}

TEST(DrawList, PolylineSkipsGaps) {
  DrawList l;
  const float xs[] = {0, 1, 2, 3, 4};
  const float ys[] = {0, 1, NAN, 3, 4};
  add_polyline(l, xs, ys, 5, 1, {1, 1, 1, 1});
  // Segments 0-1 and 3-4 survive; the two touching the NaN are dropped.
  ASSERT_EQ(l.segments.size(), 2u);
  EXPECT_FLOAT_EQ(l.segments[1].x0, 3);
}

}  // namespace
}  // namespace rubble::render
