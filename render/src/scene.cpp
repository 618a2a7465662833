// scene.cpp — camera mapping and draw-list helpers.
#include "rubble/render/scene.hpp"

#include <algorithm>
#include <cmath>

namespace rubble::render {

void world_to_pixel(const Camera& camera, int width, int height, double x, double y, double& outPx,
                    double& outPy) {
  outPx = 0.5 * width + (x - camera.cx) * camera.pixels_per_unit;
  outPy = 0.5 * height - (y - camera.cy) * camera.pixels_per_unit;
}

Camera fit_camera(double x0, double y0, double x1, double y1, int width, int height, double left,
                  double top, double right, double bottom, double margin) {
  // Grow the box by the margin, guarding against an empty box (one particle).
  double bw = std::max(x1 - x0, 1e-12);
  double bh = std::max(y1 - y0, 1e-12);
  bw *= 1 + 2 * margin;
  bh *= 1 + 2 * margin;
  const double rw = std::max(right - left, 1.0);
  const double rh = std::max(bottom - top, 1.0);
  Camera c;
  c.pixels_per_unit = std::min(rw / bw, rh / bh);
  // The box centre goes to the rectangle centre; the camera centre is the
  // world point at the image centre.
  const double bx = 0.5 * (x0 + x1), by = 0.5 * (y0 + y1);
  const double rx = 0.5 * (left + right), ry = 0.5 * (top + bottom);
  c.cx = bx - (rx - 0.5 * width) / c.pixels_per_unit;
  c.cy = by + (ry - 0.5 * height) / c.pixels_per_unit;
  return c;
}

void add_arrow(DrawList& ioList, float x0, float y0, float x1, float y1, float width,
               float head_length, float head_width, Rgba color, float dash, float gap) {
  const float dx = x1 - x0, dy = y1 - y0;
  const float len = std::sqrt(dx * dx + dy * dy);
  if (!(len > 0)) return;
  const float ux = dx / len, uy = dy / len;
  // The head never exceeds the arrow; the shaft stops inside the head so its
  // round cap does not poke out of the tip.
  const float hl = std::min(head_length, len);
  const float hw = 0.5f * head_width;
  const float bx = x1 - ux * hl, by = y1 - uy * hl;
  const float shaft = std::max(len - 0.5f * hl, 0.0f);
  ioList.segments.push_back({x0, y0, x0 + ux * shaft, y0 + uy * shaft, width, color, dash, gap});
  Triangle t;
  t.x[0] = x1;
  t.y[0] = y1;
  t.x[1] = bx - uy * hw;
  t.y[1] = by + ux * hw;
  t.x[2] = bx + uy * hw;
  t.y[2] = by - ux * hw;
  t.color[0] = t.color[1] = t.color[2] = color;
  ioList.triangles.push_back(t);
}

void add_rect(DrawList& ioList, float x0, float y0, float x1, float y1, Rgba color, bool aa) {
  add_rect_gradient_y(ioList, x0, y0, x1, y1, color, color);
  if (!aa) {
    ioList.triangles[ioList.triangles.size() - 1].aa_edges = 0;
    ioList.triangles[ioList.triangles.size() - 2].aa_edges = 0;
  }
}

void add_rect_gradient_y(DrawList& ioList, float x0, float y0, float x1, float y1, Rgba c0,
                         Rgba c1) {
  // Triangles (p00, p10, p11) and (p00, p11, p01): the diagonal p00-p11 is
  // opposite vertex 1 in the first and vertex 2 in the second.
  Triangle a;
  a.x[0] = x0, a.y[0] = y0, a.color[0] = c0;
  a.x[1] = x1, a.y[1] = y0, a.color[1] = c0;
  a.x[2] = x1, a.y[2] = y1, a.color[2] = c1;
  a.aa_edges = static_cast<std::uint8_t>(7 & ~2);
  Triangle b;
  b.x[0] = x0, b.y[0] = y0, b.color[0] = c0;
  b.x[1] = x1, b.y[1] = y1, b.color[1] = c1;
  b.x[2] = x0, b.y[2] = y1, b.color[2] = c1;
  b.aa_edges = static_cast<std::uint8_t>(7 & ~4);
  ioList.triangles.push_back(a);
  ioList.triangles.push_back(b);
}

void add_polyline(DrawList& ioList, const float* xs, const float* ys, std::size_t n, float width,
                  Rgba color, float dash, float gap) {
  float along = 0;
  for (std::size_t k = 1; k < n; ++k) {
    if (!std::isfinite(xs[k - 1]) || !std::isfinite(ys[k - 1]) || !std::isfinite(xs[k]) ||
        !std::isfinite(ys[k]))
      continue;  // a gap in the data breaks the line
    ioList.segments.push_back({xs[k - 1], ys[k - 1], xs[k], ys[k], width, color, dash, gap, along});
    along += std::hypot(xs[k] - xs[k - 1], ys[k] - ys[k - 1]);
  }
}

}  // namespace rubble::render
