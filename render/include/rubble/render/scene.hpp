// rubble/render/scene.hpp — draw lists: what the renderer draws, without GL.
//
// A Scene is a canvas size, a background colour, a camera and an ordered list
// of DrawLists. Lists are drawn in order (later lists on top); inside one list
// circles are drawn first, then segments, then triangles, then texts, each in
// the order they were added (circles centred outside the image or wider than
// the GL point size limit are drawn after the list's other circles). Everything here is plain data,
// so layer and plot building is unit-testable without an OpenGL context (MuJoCo's split between
// mjv_updateScene and mjr_render).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace rubble::render {

// A colour with straight (not premultiplied) alpha, components in [0, 1].
struct Rgba {
  float r = 0, g = 0, b = 0, a = 1;
  friend bool operator==(const Rgba&, const Rgba&) = default;
};

// Coordinates of a draw list.
enum class Space : std::uint8_t {
  World,  // scene units (metres), y up, mapped through the Scene's camera
  Pixel,  // pixels, origin at the image's top-left corner, y down
};

// A filled disc of radius `radius` with an optional ring drawn inside its edge
// (ring from radius - outline_width to radius). Lengths in the list's units.
struct Circle {
  float x = 0, y = 0, radius = 0;
  Rgba fill{};
  Rgba outline{0, 0, 0, 0};
  float outline_width = 0;
};

// A straight stroke with round caps; width in the list's units (drawn at least
// one pixel wide). dash > 0 makes it dashed: dash on, gap off, starting
// dash_offset into the pattern at (x0, y0) (polylines carry the offset on so
// the pattern runs on across their segments).
struct Segment {
  float x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  float width = 1;
  Rgba color{};
  float dash = 0, gap = 0;
  float dash_offset = 0;
};

// A filled triangle with per-vertex colours (linearly interpolated). Bit k of
// aa_edges anti-aliases the edge opposite vertex k; interior edges of a mesh
// (e.g. the diagonal of a rectangle) leave their bit clear so no seam shows.
struct Triangle {
  float x[3] = {0, 0, 0}, y[3] = {0, 0, 0};
  Rgba color[3]{};
  std::uint8_t aa_edges = 7;
};

enum class HAlign : std::uint8_t { Left, Center, Right };
enum class VAlign : std::uint8_t { Baseline, Top, Middle, Bottom };

// A UTF-8 label anchored at (x, y) in the list's units; the font size is
// always in pixels. rotate90 turns it anticlockwise by 90 degrees about the
// anchor (for y-axis titles).
struct Text {
  float x = 0, y = 0;
  std::string text;
  float size_px = 16;
  Rgba color{1, 1, 1, 1};
  HAlign halign = HAlign::Left;
  VAlign valign = VAlign::Baseline;
  bool rotate90 = false;
};

struct DrawList {
  std::string name;  // layer name, for tests and diagnostics
  Space space = Space::World;
  std::vector<Circle> circles;
  std::vector<Segment> segments;
  std::vector<Triangle> triangles;
  std::vector<Text> texts;
};

// World-to-pixel mapping: world point (cx, cy) lands on the image centre and
// one world unit spans pixels_per_unit pixels on both axes.
struct Camera {
  double cx = 0, cy = 0;
  double pixels_per_unit = 1;
};

struct Scene {
  int width = 1920, height = 1080;  // pixels
  Rgba background{0, 0, 0, 1};
  Camera camera{};
  std::vector<DrawList> lists;  // drawn in order
};

// World point -> pixel position (origin top-left, y down) under `camera` for a
// width x height image.
void world_to_pixel(const Camera& camera, int width, int height, double x, double y, double& outPx,
                    double& outPy);

// Fits a camera so the world box [x0, x1] x [y0, y1] fills the pixel rectangle
// [left, right] x [top, bottom] of a width x height image, keeping aspect
// ratio, with `margin` (fraction of the box size) of free space around it.
Camera fit_camera(double x0, double y0, double x1, double y1, int width, int height, double left,
                  double top, double right, double bottom, double margin);

// Helpers that append primitives to a list.
// An arrow from (x0, y0) to (x1, y1): a (possibly dashed) shaft and a solid
// triangular head of length head_length and width head_width at (x1, y1).
void add_arrow(DrawList& ioList, float x0, float y0, float x1, float y1, float width,
               float head_length, float head_width, Rgba color, float dash = 0, float gap = 0);
// An axis-aligned filled rectangle (two triangles, outer edges anti-aliased
// when aa is true).
void add_rect(DrawList& ioList, float x0, float y0, float x1, float y1, Rgba color,
              bool aa = false);
// A rectangle with a colour gradient from c0 at (x0, y0)-(x1, y0) to c1 at
// (x0, y1)-(x1, y1), i.e. along y.
void add_rect_gradient_y(DrawList& ioList, float x0, float y0, float x1, float y1, Rgba c0,
                         Rgba c1);
// A polyline through n points as n-1 segments (round caps join them).
void add_polyline(DrawList& ioList, const float* xs, const float* ys, std::size_t n, float width,
                  Rgba color, float dash = 0, float gap = 0);

}  // namespace rubble::render
