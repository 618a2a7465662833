// image.cpp — PNG read/write with libpng, comparison and tiling.
#include "rubble/render/image.hpp"

#include <png.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>

#include "rubble/error.hpp"

namespace rubble::render {

namespace {

std::uint8_t to_byte(float v) {
  const float c = std::clamp(v, 0.0f, 1.0f);
  return static_cast<std::uint8_t>(std::lround(c * 255.0f));
}

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

}  // namespace

Image::Image(int w, int h, Rgba fill) : width(w), height(h) {
  rgba.resize(std::size_t(w) * std::size_t(h) * 4);
  const std::uint8_t px[4] = {to_byte(fill.r), to_byte(fill.g), to_byte(fill.b), to_byte(fill.a)};
  for (std::size_t k = 0; k < rgba.size(); k += 4) std::memcpy(&rgba[k], px, 4);
}

void write_png(const Image& image, const std::string& path) {
  if (image.width <= 0 || image.height <= 0) throw Error("write_png " + path + ": empty image");
  std::unique_ptr<std::FILE, FileCloser> file(std::fopen(path.c_str(), "wb"));
  if (!file) throw Error("write_png " + path + ": cannot open for writing");
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) {
    png_destroy_write_struct(&png, &info);
    throw Error("write_png " + path + ": out of memory");
  }
  // libpng reports errors by longjmp; no C++ objects with destructors are
  // created between setjmp and the end of the write.
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw Error("write_png " + path + ": write failed (disk full?)");
  }
  png_init_io(png, file.get());
  // Fast zlib level: frames of a movie are written often, size matters less.
  png_set_compression_level(png, 3);
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.width),
               static_cast<png_uint_32>(image.height), 8, PNG_COLOR_TYPE_RGB_ALPHA,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < image.height; ++y)
    png_write_row(png, const_cast<png_bytep>(image.pixel(0, y)));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  if (std::fflush(file.get()) != 0) throw Error("write_png " + path + ": write failed");
}

Image read_png(const std::string& path) {
  png_image img;
  std::memset(&img, 0, sizeof img);
  img.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&img, path.c_str()))
    throw Error("read_png " + path + ": " + img.message);
  img.format = PNG_FORMAT_RGBA;
  Image out;
  out.width = static_cast<int>(img.width);
  out.height = static_cast<int>(img.height);
  out.rgba.resize(PNG_IMAGE_SIZE(img));
  if (!png_image_finish_read(&img, nullptr, out.rgba.data(), 0, nullptr)) {
    const std::string msg = img.message;
    png_image_free(&img);
    throw Error("read_png " + path + ": " + msg);
  }
  return out;
}

ImageDiff compare_images(const Image& a, const Image& b, int tolerance) {
  ImageDiff d;
  d.same_size = a.width == b.width && a.height == b.height;
  if (!d.same_size) return d;
  d.diff = Image(a.width, a.height, {0, 0, 0, 1});
  const std::size_t n = std::size_t(a.width) * std::size_t(a.height);
  std::size_t within = 0;
  double sq = 0;
  for (std::size_t p = 0; p < n; ++p) {
    int worst = 0;
    for (int c = 0; c < 4; ++c) {
      const int e = std::abs(int(a.rgba[4 * p + c]) - int(b.rgba[4 * p + c]));
      worst = std::max(worst, e);
      if (c < 3) {
        sq += double(e) * double(e);
        d.diff.rgba[4 * p + c] = static_cast<std::uint8_t>(std::min(255, 8 * e));
      }
    }
    d.max_channel_diff = std::max(d.max_channel_diff, worst);
    if (worst <= tolerance) ++within;
  }
  d.fraction_within = n ? double(within) / double(n) : 1.0;
  const double mse = n ? sq / (3.0 * double(n)) : 0.0;
  d.psnr_db =
      mse > 0 ? 10.0 * std::log10(255.0 * 255.0 / mse) : std::numeric_limits<double>::infinity();
  return d;
}

Image tile_images(const std::vector<Image>& panels, int cols, int gap, Rgba background) {
  if (panels.empty() || cols <= 0) throw Error("tile_images: no panels or cols <= 0");
  int cw = 0, ch = 0;
  for (const Image& p : panels) cw = std::max(cw, p.width), ch = std::max(ch, p.height);
  const int n = static_cast<int>(panels.size());
  const int rows = (n + cols - 1) / cols;
  Image out(cols * cw + (cols + 1) * gap, rows * ch + (rows + 1) * gap, background);
  for (int k = 0; k < n; ++k) {
    const Image& p = panels[static_cast<std::size_t>(k)];
    const int ox = gap + (k % cols) * (cw + gap) + (cw - p.width) / 2;
    const int oy = gap + (k / cols) * (ch + gap) + (ch - p.height) / 2;
    for (int y = 0; y < p.height; ++y)
      std::memcpy(out.pixel(ox, oy + y), p.pixel(0, y), std::size_t(p.width) * 4);
  }
  return out;
}

}  // namespace rubble::render
