// text.cpp — FreeType glyph rasterisation and single-line text layout.
#include "rubble/render/text.hpp"

#include <ft2build.h>
#include FT_FREETYPE_H

#include <cmath>

#include "rubble/error.hpp"

namespace rubble::render {

struct Font::Impl {
  FT_Library library = nullptr;
  FT_Face face = nullptr;
  int current_size = 0;
};

Font::Font(const std::string& path) : impl_(std::make_unique<Impl>()), path_(path) {
  if (FT_Init_FreeType(&impl_->library) != 0) throw Error("font: cannot initialise FreeType");
  if (FT_New_Face(impl_->library, path.c_str(), 0, &impl_->face) != 0) {
    FT_Done_FreeType(impl_->library);
    throw Error(
        "font " + path +
        ": cannot open (install the Debian package fonts-dejavu-core for the default font)");
  }
}

Font::~Font() {
  FT_Done_Face(impl_->face);
  FT_Done_FreeType(impl_->library);
}

Font& Font::default_font() {
  static Font font(RUBBLE_FONT_PATH);
  return font;
}

int font_pixel_size(float size_px) {
  const long s = std::lround(size_px);
  return s < 6 ? 6 : static_cast<int>(s);
}

const GlyphBitmap& Font::glyph(char32_t codepoint, int size_px) {
  const auto key = std::make_pair(size_px, codepoint);
  if (auto it = cache_.find(key); it != cache_.end()) return it->second;
  if (impl_->current_size != size_px) {
    FT_Set_Pixel_Sizes(impl_->face, 0, static_cast<FT_UInt>(size_px));
    impl_->current_size = size_px;
  }
  GlyphBitmap g;
  const FT_UInt index = FT_Get_Char_Index(impl_->face, codepoint);
  if (FT_Load_Glyph(impl_->face, index, FT_LOAD_RENDER | FT_LOAD_TARGET_NORMAL) == 0) {
    const FT_GlyphSlot slot = impl_->face->glyph;
    const FT_Bitmap& bm = slot->bitmap;
    g.width = static_cast<int>(bm.width);
    g.rows = static_cast<int>(bm.rows);
    g.left = slot->bitmap_left;
    g.top = slot->bitmap_top;
    g.advance = static_cast<float>(slot->advance.x) / 64.0f;
    g.coverage.resize(static_cast<std::size_t>(g.width) * static_cast<std::size_t>(g.rows));
    for (int r = 0; r < g.rows; ++r)
      for (int c = 0; c < g.width; ++c)
        g.coverage[static_cast<std::size_t>(r * g.width + c)] =
            bm.buffer[static_cast<std::ptrdiff_t>(r) * bm.pitch + c];
  }
  return cache_.emplace(key, std::move(g)).first->second;
}

TextExtent Font::measure(const std::string& utf8, int size_px) {
  TextExtent e;
  for (char32_t c : decode_utf8(utf8)) e.width += glyph(c, size_px).advance;
  if (impl_->current_size != size_px) {
    FT_Set_Pixel_Sizes(impl_->face, 0, static_cast<FT_UInt>(size_px));
    impl_->current_size = size_px;
  }
  const FT_Size_Metrics& m = impl_->face->size->metrics;
  e.ascent = static_cast<float>(m.ascender) / 64.0f;
  e.descent = -static_cast<float>(m.descender) / 64.0f;
  return e;
}

std::vector<PlacedGlyph> Font::layout(const std::string& utf8, int size_px, float x, float y,
                                      HAlign halign, VAlign valign) {
  const TextExtent e = measure(utf8, size_px);
  // The pen starts at the left end of the baseline.
  float pen = x;
  if (halign == HAlign::Center) pen -= 0.5f * e.width;
  if (halign == HAlign::Right) pen -= e.width;
  // Middle centres digits and capitals (cap height ~ 0.73 em for DejaVu Sans)
  // rather than the full ascender box, which looks too low.
  float base = y;
  if (valign == VAlign::Top) base += e.ascent;
  if (valign == VAlign::Bottom) base -= e.descent;
  if (valign == VAlign::Middle) base += 0.5f * 0.73f * static_cast<float>(size_px);
  const auto base_px = static_cast<int>(std::lround(base));
  std::vector<PlacedGlyph> out;
  for (char32_t c : decode_utf8(utf8)) {
    const GlyphBitmap& g = glyph(c, size_px);
    out.push_back({c, static_cast<int>(std::lround(pen)) + g.left, base_px - g.top});
    pen += g.advance;
  }
  return out;
}

std::u32string decode_utf8(const std::string& utf8) {
  std::u32string out;
  const auto* s = reinterpret_cast<const unsigned char*>(utf8.data());
  const std::size_t n = utf8.size();
  std::size_t i = 0;
  while (i < n) {
    const unsigned char b = s[i];
    int extra = 0;
    char32_t cp = 0;
    if (b < 0x80) {
      cp = b;
    } else if ((b & 0xE0) == 0xC0) {
      extra = 1, cp = b & 0x1F;
    } else if ((b & 0xF0) == 0xE0) {
      extra = 2, cp = b & 0x0F;
    } else if ((b & 0xF8) == 0xF0) {
      extra = 3, cp = b & 0x07;
    } else {
      out.push_back(0xFFFD);
      ++i;
      continue;
    }
    // A sequence cut short by the end of the string.
    if (i + static_cast<std::size_t>(extra) >= n) {
      out.push_back(0xFFFD);
      break;
    }
    bool ok = true;
    for (int k = 1; k <= extra; ++k) {
      const unsigned char c = s[i + static_cast<std::size_t>(k)];
      if ((c & 0xC0) != 0x80) ok = false;
      cp = (cp << 6) | (c & 0x3F);
    }
    if (!ok) {
      out.push_back(0xFFFD);
      ++i;
      continue;
    }
    out.push_back(cp);
    i += static_cast<std::size_t>(extra) + 1;
  }
  return out;
}

}  // namespace rubble::render
