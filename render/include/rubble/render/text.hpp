// rubble/render/text.hpp — text layout and glyph rasterisation with FreeType.
//
// The default font is DejaVu Sans (Debian package fonts-dejavu-core). Glyphs
// are rasterised at integer pixel sizes with FreeType's anti-aliasing; layout
// places them on whole pixels (crisp text) and ignores kerning.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "rubble/render/scene.hpp"

namespace rubble::render {

// A rasterised glyph: 8-bit coverage, rows top to bottom.
struct GlyphBitmap {
  int width = 0, rows = 0;
  int left = 0, top = 0;               // offset of the bitmap's top-left from the pen, y up
  float advance = 0;                   // pen advance, pixels
  std::vector<std::uint8_t> coverage;  // (rows x width)
};

// One glyph placed by layout(): its bitmap's top-left pixel position (y down).
struct PlacedGlyph {
  char32_t codepoint = 0;
  int x = 0, y = 0;
};

struct TextExtent {
  float width = 0;    // advance width, pixels
  float ascent = 0;   // above the baseline, pixels (font's ascender)
  float descent = 0;  // below the baseline, pixels, >= 0
};

class Font {
 public:
  // Opens a TrueType/OpenType file; throws rubble::Error naming the file.
  explicit Font(const std::string& path);
  ~Font();
  Font(const Font&) = delete;
  Font& operator=(const Font&) = delete;

  // The default font (DejaVu Sans), opened once per process.
  static Font& default_font();

  const std::string& path() const { return path_; }
  // Rasterises one code point at `size_px` (cached). Missing glyphs fall back
  // to the font's .notdef box.
  const GlyphBitmap& glyph(char32_t codepoint, int size_px);
  TextExtent measure(const std::string& utf8, int size_px);
  // Places the glyphs of `utf8` horizontally from the anchor (x, y) (pixels,
  // y down) aligned as asked; rotated text is laid out unrotated.
  std::vector<PlacedGlyph> layout(const std::string& utf8, int size_px, float x, float y,
                                  HAlign halign, VAlign valign);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string path_;
  std::map<std::pair<int, char32_t>, GlyphBitmap> cache_;
};

// Decodes UTF-8 into code points (invalid bytes become U+FFFD).
std::u32string decode_utf8(const std::string& utf8);

// The pixel size a Text of size_px is drawn at (rounded, at least 6).
int font_pixel_size(float size_px);

}  // namespace rubble::render
