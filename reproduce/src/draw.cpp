// draw.cpp — drawing helpers of the reproduction's figures
// (draw.hpp): frames of a record as layer inputs, maps, panels,
// plots and their files.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "draw.hpp"
#include "rubble/error.hpp"

namespace rubble::reproduce::figures {

namespace fs = std::filesystem;
using render::Image;
using render::Rgba;

std::string fmt(const char* f, double a) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, a);
  return buf;
}

render::LayerInputs frame_inputs(const CaseResult& c, const RecordReader& rec, int k, FrameBuf& b) {
  b.f = rec.frame(k);
  const RecordStatic& st = rec.statics();
  const double scale = 1.0 / c.units.sigma0;
  b.stress_nd.resize(b.f.stress.size());
  for (std::size_t q = 0; q < b.f.stress.size(); ++q) b.stress_nd[q] = b.f.stress[q] * scale;
  b.pairs.clear();
  for (const Contact& ct : b.f.contacts) b.pairs.push_back({ct.i, ct.j, ct.flags});
  render::LayerInputs in;
  in.x = b.f.x;
  in.y = b.f.y;
  in.radius = st.radius;
  in.vx = b.f.vx;
  in.vy = b.f.vy;
  in.stress0 = c.structure.trace;
  in.stress = b.stress_nd;
  in.contacts = b.pairs;
  if (!b.f.coordination.empty()) in.coordination = b.f.coordination;
  in.chain = c.chain;
  in.impact = render::ImpactMark{c.impact_particle, c.impact_dir[0], c.impact_dir[1]};
  in.tau = b.f.time / c.units.t0;
  in.v0 = c.units.v0;
  return in;
}

// Draws the named layers of frame k of a case.
Image draw_frame(render::Renderer& r, const CaseResult& c, const RecordReader& rec, int k,
                 const std::vector<std::string>& layers, render::LayerOptions opt,
                 const std::string& title) {
  FrameBuf b;
  const render::LayerInputs in = frame_inputs(c, rec, k, b);
  opt.title = title;
  const render::Scene scene = render::build_layers(layers, in, opt);
  return r.render(scene);
}

// A camera fitted to the pre-impact aggregate (shared by a case's frames so
// panels line up).
render::Camera aggregate_camera(const CaseResult& c, const RecordReader& rec, int w, int h) {
  FrameBuf b;
  const render::LayerInputs in = frame_inputs(c, rec, 0, b);
  render::LayerOptions opt;
  opt.width = w;
  opt.height = h;
  const std::vector<std::string> layers{"stress0"};
  return render::build_layers(layers, in, opt).camera;
}

void save(const Image& img, const FigureOptions& o, const std::string& file) {
  render::write_png(img, (fs::path(o.out_dir) / file).string());
  if (o.log) o.log("  wrote " + file);
}

Image tile(const std::vector<Image>& panels, int cols) {
  return render::tile_images(panels, cols, 6, Rgba{0.15f, 0.15f, 0.15f, 1});
}

Image draw_plot(render::Renderer& r, render::PlotSpec spec, const FigureOptions& o) {
  spec.width = o.plot_width;
  spec.height = o.plot_height;
  return r.render(render::build_plot(spec));
}

// "S% on chains (chance C%)": the share of the movers (impacted one
// excluded) that are force-chain particles and the share chance gives at
// the same distances from the impact (FrameMetrics).
std::string chain_share(const FrameMetrics& m) {
  if (m.moving_response == 0) return "no movers";
  return fmt("%.0f%%", 100.0 * m.moving_chain / m.moving_response) + " of " +
         std::to_string(m.moving_response) + " on chains (chance " +
         fmt("%.0f%%", 100.0 * m.moving_chain_chance / m.moving_response) + ")";
}

}  // namespace rubble::reproduce::figures
