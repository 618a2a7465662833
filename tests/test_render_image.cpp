// test_render_image.cpp — PNG round trip, comparison and tiling.
#include "rubble/render/image.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "rubble/error.hpp"

namespace rubble::render {
namespace {

std::string temp_path(const std::string& name) {
  return (std::filesystem::path(RUBBLE_BINARY_DIR) / name).string();
}

Image gradient(int w, int h) {
  Image img(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = img.pixel(x, y);
      p[0] = std::uint8_t(x * 255 / (w - 1));
      p[1] = std::uint8_t(y * 255 / (h - 1));
      p[2] = std::uint8_t((x + y) % 256);
      p[3] = std::uint8_t(255 - x % 7);
    }
  return img;
}

TEST(Png, RoundTripIsExact) {
  const Image a = gradient(37, 21);  // odd sizes on purpose
  const std::string path = temp_path("test_render_image_roundtrip.png");
  write_png(a, path);
  const Image b = read_png(path);
  ASSERT_EQ(b.width, 37);
  ASSERT_EQ(b.height, 21);
  EXPECT_EQ(a.rgba, b.rgba);
}

TEST(Png, ErrorsNameThePath) {
  try {
    read_png("/nonexistent/dir/x.png");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/x.png"), std::string::npos);
  }
  EXPECT_THROW(write_png(gradient(4, 4), "/nonexistent/dir/y.png"), Error);
}

TEST(Compare, IdenticalImagesMatchFully) {
  const Image a = gradient(16, 16);
  const ImageDiff d = compare_images(a, a, 0);
  EXPECT_TRUE(d.same_size);
  EXPECT_DOUBLE_EQ(d.fraction_within, 1);
  EXPECT_EQ(d.max_channel_diff, 0);
  EXPECT_TRUE(std::isinf(d.psnr_db));
}

TEST(Compare, CountsPixelsBeyondTolerance) {
  const Image a = gradient(10, 10);
  Image b = a;
  b.pixel(3, 3)[0] = std::uint8_t(b.pixel(3, 3)[0] ^ 0x40);                          // off by 64
  b.pixel(4, 4)[1] = std::uint8_t(b.pixel(4, 4)[1] > 0 ? b.pixel(4, 4)[1] - 1 : 1);  // off by 1
  const ImageDiff d = compare_images(a, b, 2);
  EXPECT_DOUBLE_EQ(d.fraction_within, 0.99);
  EXPECT_EQ(d.max_channel_diff, 64);
  // MSE = (64^2 + 1) / 300 -> PSNR = 10 log10(255^2 / MSE).
  EXPECT_NEAR(d.psnr_db, 10 * std::log10(255.0 * 255 / (4097.0 / 300)), 1e-9);
  EXPECT_EQ(d.diff.pixel(3, 3)[0], 255);  // 8 x 64, saturated
  EXPECT_FALSE(compare_images(a, gradient(10, 11), 2).same_size);
}

TEST(Tile, PlacesPanelsRowMajorWithGaps) {
  const Image red(4, 3, {1, 0, 0, 1}), blue(4, 3, {0, 0, 1, 1});
  const Image t = tile_images({red, blue, blue}, 2, 1, {0, 0, 0, 1});
  ASSERT_EQ(t.width, 2 * 4 + 3);
  ASSERT_EQ(t.height, 2 * 3 + 3);
  EXPECT_EQ(t.pixel(0, 0)[0], 0);    // gap
  EXPECT_EQ(t.pixel(1, 1)[0], 255);  // first panel, red
  EXPECT_EQ(t.pixel(6, 1)[2], 255);  // second panel, blue
  EXPECT_EQ(t.pixel(1, 5)[2], 255);  // third panel, second row
  EXPECT_EQ(t.pixel(6, 5)[2], 0);    // empty cell
  EXPECT_THROW(tile_images({}, 2, 1, {}), Error);
}

}  // namespace
}  // namespace rubble::render
