// test_render_text.cpp — UTF-8 decoding, glyphs and layout with FreeType.
#include "rubble/render/text.hpp"

#include <gtest/gtest.h>

#include "rubble/error.hpp"

namespace rubble::render {
namespace {

TEST(Utf8, DecodesMultiByteAndReplacesInvalid) {
  EXPECT_EQ(decode_utf8("a\xcf\x84\xe2\x82\x80"), (std::u32string{U'a', 0x3C4, 0x2080}));
  EXPECT_EQ(decode_utf8("\xff"
                        "b"),
            (std::u32string{0xFFFD, U'b'}));
  EXPECT_EQ(decode_utf8("\xe2\x82"), (std::u32string{0xFFFD}));  // cut short
  EXPECT_EQ(decode_utf8("\xf0\x9f\x98\x80"), (std::u32string{0x1F600}));
}

TEST(Font, HasTheGlyphsTheLabelsUse) {
  Font& f = Font::default_font();
  // tau, sigma, subscript zero/one/two, superscript minus: all in DejaVu Sans.
  for (char32_t c : {U'A', char32_t(0x3C4), char32_t(0x3C3), char32_t(0x2080), char32_t(0x2081),
                     char32_t(0x2082), char32_t(0x207B)}) {
    const GlyphBitmap& g = f.glyph(c, 20);
    EXPECT_GT(g.width * g.rows, 0) << "code point " << std::uint32_t(c);
    int ink = 0;
    for (auto v : g.coverage) ink += v;
    EXPECT_GT(ink, 0) << "code point " << std::uint32_t(c);
  }
}

TEST(Font, MeasureGrowsWithTextAndSize) {
  Font& f = Font::default_font();
  const float a = f.measure("tau", 20).width, b = f.measure("tau = 1", 20).width;
  EXPECT_GT(b, a);
  EXPECT_NEAR(f.measure("tau", 40).width, 2 * a, 2);  // hinting moves a pixel or two
  EXPECT_GT(f.measure("X", 20).ascent, 10);
}

TEST(Font, LayoutAlignsOnTheAnchor) {
  Font& f = Font::default_font();
  const float w = f.measure("100", 16).width;
  const auto left = f.layout("100", 16, 50, 30, HAlign::Left, VAlign::Baseline);
  const auto centre = f.layout("100", 16, 50, 30, HAlign::Center, VAlign::Baseline);
  const auto right = f.layout("100", 16, 50, 30, HAlign::Right, VAlign::Baseline);
  ASSERT_EQ(left.size(), 3u);
  // Shifts of w/2 and w, each rounded to whole pixels.
  EXPECT_NEAR(left[0].x - centre[0].x, 0.5f * w, 1);
  EXPECT_NEAR(left[0].x - right[0].x, w, 1);
  // Top alignment moves glyphs down by the ascent.
  const auto top = f.layout("100", 16, 50, 30, HAlign::Left, VAlign::Top);
  EXPECT_NEAR(top[0].y - left[0].y, f.measure("100", 16).ascent, 1);
}

TEST(Font, MissingFileThrowsNamingIt) {
  try {
    Font f("/no/such/font.ttf");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/no/such/font.ttf"), std::string::npos);
  }
}

}  // namespace
}  // namespace rubble::render
