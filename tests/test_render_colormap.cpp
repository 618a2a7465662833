// test_render_colormap.cpp — colour maps and value scales.
#include "rubble/render/colormap.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace rubble::render {
namespace {

TEST(Colormap, GrayEndsAreBlackAndWhite) {
  EXPECT_EQ(sample(Colormap::Gray, 0), (Rgba{0, 0, 0, 1}));
  EXPECT_EQ(sample(Colormap::Gray, 1), (Rgba{1, 1, 1, 1}));
  EXPECT_FLOAT_EQ(sample(Colormap::Gray, 0.25).g, 0.25f);
}

TEST(Colormap, ClampsAndMapsNaNToTheLowEnd) {
  EXPECT_EQ(sample(Colormap::BlueRed, -3), sample(Colormap::BlueRed, 0));
  EXPECT_EQ(sample(Colormap::BlueRed, 7), sample(Colormap::BlueRed, 1));
  EXPECT_EQ(sample(Colormap::PurpleYellow, NAN), sample(Colormap::PurpleYellow, 0));
}

TEST(Colormap, BlueRedRunsFromBlueToRed) {
  const Rgba lo = sample(Colormap::BlueRed, 0), hi = sample(Colormap::BlueRed, 1);
  EXPECT_EQ(lo, (Rgba{0, 0, 1, 1}));
  EXPECT_EQ(hi, (Rgba{1, 0, 0, 1}));
  // The middle of the rainbow is green.
  EXPECT_EQ(sample(Colormap::BlueRed, 0.5), (Rgba{0, 1, 0, 1}));
}

TEST(Colormap, PurpleYellowRunsFromPurpleToYellow) {
  const Rgba lo = sample(Colormap::PurpleYellow, 0), hi = sample(Colormap::PurpleYellow, 1);
  EXPECT_GT(lo.b, lo.r);  // purple: blue dominates, little green
  EXPECT_LT(lo.g, 0.1f);
  EXPECT_GT(hi.r, 0.9f);  // yellow: red and green high, blue low
  EXPECT_GT(hi.g, 0.9f);
  EXPECT_LT(hi.b, 0.2f);
}

TEST(Scale, LinearClampsAndReverses) {
  const Scale s{0, -100, false};  // Tr(sigma0): 0 weak -> -100 strong
  EXPECT_DOUBLE_EQ(s(0), 0);
  EXPECT_DOUBLE_EQ(s(-50), 0.5);
  EXPECT_DOUBLE_EQ(s(-100), 1);
  EXPECT_DOUBLE_EQ(s(-250), 1);  // beyond the range: clamped
  EXPECT_DOUBLE_EQ(s(30), 0);    // tensile: weakest
}

TEST(Scale, LogIsLinearInDecades) {
  const Scale s{0.01, 10, true};
  EXPECT_NEAR(s(0.01), 0, 1e-12);
  EXPECT_NEAR(s(0.1), 1.0 / 3, 1e-12);
  EXPECT_NEAR(s(1), 2.0 / 3, 1e-12);
  EXPECT_NEAR(s(10), 1, 1e-12);
  EXPECT_DOUBLE_EQ(s(0), 0);  // log of zero saturates low
}

TEST(Scale, DegenerateRangeIsAStep) {
  const Scale s{2, 2, false};
  EXPECT_DOUBLE_EQ(s(1.9), 0);
  EXPECT_DOUBLE_EQ(s(2), 1);
}

}  // namespace
}  // namespace rubble::render
