// render_command.cpp — `rubble bench render`: frames per second of the frame
// pipeline (render::FramePipeline) writing PNGs only, the MP4 only, and both.
//
//   rubble bench render                 N = 3000, stress0 + speed, 1920x1080
//   rubble bench render --json          one JSON object: n, width, height,
//                                       layers, fps_png, fps_mp4, fps_both
//
// The particles are the shipped aggregate (scenarios/aggregates/
// bidisperse_3000.h5, or --aggregate) with its pre-impact Tr(sigma0); the
// speed layer shows a synthetic pulse running across the aggregate (about
// half of the particles above u_th), moving from frame to frame as in a
// movie of the propagation. Scenes are built on the calling thread, as
// `rubble render` and `rubble run` do, and count in the time. Each figure is
// frames / wall seconds from the pipeline's start to the finished files,
// with the process's CPU time (all threads) per frame: on a shared machine
// the wall-clock rate falls with the load, the CPU per frame much less; the
// 1-minute load average is printed alongside.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "measure.hpp"
#include "rubble/bench/commands.hpp"
#include "rubble/error.hpp"
#include "rubble/record.hpp"
#include "rubble/render/frame_pipeline.hpp"
#include "rubble/render/layers.hpp"
#include "rubble/runner.hpp"
#include "rubble/units.hpp"
#include "rubble/world_analysis.hpp"

namespace rubble::bench {

namespace {

namespace fs = std::filesystem;

struct Options {
  std::string aggregate = "scenarios/aggregates/bidisperse_3000.h5";
  std::string layers = "stress0,speed";
  std::string size = "1920x1080";
  std::string out;  // default: a temporary folder, removed afterwards
  int frames = 90;
  bool json = false;
};

struct Particles {
  std::vector<double> x, y, r, vx, vy, trace0;
  double v0 = 1;
};

Particles load(const std::string& path) {
  World w = load_checkpoint(path, 1);
  const StateView s = w.state();
  Particles p;
  p.x.assign(s.x.begin(), s.x.end());
  p.y.assign(s.y.begin(), s.y.end());
  p.r.assign(s.radius.begin(), s.radius.end());
  const Units u = compute_units(s.x, s.y, s.radius, s.mass, w.def().gravitational_constant);
  p.v0 = u.v0;
  std::vector<double> stress;
  std::vector<std::int32_t> coordination;
  frame_stress(w, stress, coordination);
  p.trace0.resize(p.x.size());
  for (std::size_t k = 0; k < p.x.size(); ++k)
    p.trace0[k] = (stress[4 * k] + stress[4 * k + 3]) / u.sigma0;
  p.vx.resize(p.x.size());
  p.vy.resize(p.x.size());
  return p;
}

// A ring-shaped speed pulse from the leftmost particle, its front moving by
// 1/frames of the aggregate's width per frame.
render::LayerInputs frame_inputs(Particles& p, int k, int frames) {
  double x0 = p.x[0], x1 = p.x[0];
  std::size_t left = 0;
  for (std::size_t i = 0; i < p.x.size(); ++i) {
    if (p.x[i] < x0) x0 = p.x[i], left = i;
    x1 = std::max(x1, p.x[i]);
  }
  const double front = (x1 - x0) * (0.1 + 0.9 * k / double(frames));
  for (std::size_t i = 0; i < p.x.size(); ++i) {
    const double dx = p.x[i] - p.x[left], dy = p.y[i] - p.y[left];
    const double d = std::hypot(dx, dy);
    const double u = 10 * std::exp(-std::fabs(d - front) / (0.15 * (x1 - x0)));
    p.vx[i] = u * p.v0 * dx / (d + 1e-9);
    p.vy[i] = u * p.v0 * dy / (d + 1e-9);
  }
  render::LayerInputs in;
  in.x = p.x, in.y = p.y, in.radius = p.r, in.vx = p.vx, in.vy = p.vy, in.stress0 = p.trace0;
  in.impact = render::ImpactMark{static_cast<std::int32_t>(left), 1, 0};
  in.tau = 1e-5 * k;
  in.v0 = p.v0;
  return in;
}

struct Result {
  double fps = 0;
  double cpu_ms = 0;  // CPU time of all threads per frame
};

// Frames per second and CPU per frame of one configuration.
Result run(Particles& p, const std::vector<std::string>& layers, int w, int h, int frames, bool png,
           bool movie, const std::string& dir) {
  render::LayerOptions lo;
  lo.width = w, lo.height = h;
  render::PipelineOptions po;
  po.width = w, po.height = h;
  if (movie) po.movie = (fs::path(dir) / "bench.mp4").string();
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = process_cpu_seconds();
  render::FramePipeline pipe(po);
  for (int k = 0; k < frames; ++k) {
    render::Scene scene = render::build_layers(layers, frame_inputs(p, k, frames), lo);
    if (!lo.camera) lo.camera = scene.camera;
    char name[32];
    std::snprintf(name, sizeof name, "bench_%04d.png", k);
    pipe.submit(std::move(scene), png ? (fs::path(dir) / name).string() : std::string());
  }
  pipe.finish();
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return {frames / s, 1e3 * (process_cpu_seconds() - c0) / frames};
}

}  // namespace

void add_render_command(CLI::App& bench) {
  auto* cmd = bench.add_subcommand(
      "render", "Frames per second of the frame pipeline: PNG only, MP4 only, both");
  auto o = std::make_shared<Options>();
  cmd->add_option("--aggregate", o->aggregate, "Particles (aggregate or record .h5)")
      ->capture_default_str();
  cmd->add_option("--layers", o->layers, "Comma-separated layer list")->capture_default_str();
  cmd->add_option("--size", o->size, "Image size WxH")->capture_default_str();
  cmd->add_option("--frames", o->frames, "Frames per configuration")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("-o,--out", o->out, "Keep the outputs in this folder (default: a temporary one)");
  cmd->add_flag("--json", o->json, "One JSON object instead of the table");
  cmd->callback([o] {
    int w = 0, h = 0;
    if (std::sscanf(o->size.c_str(), "%dx%d", &w, &h) != 2 || w < 16 || h < 16)
      throw Error("--size " + o->size + ": expected WxH, e.g. 1920x1080");
    const std::vector<std::string> layers = render::parse_layer_list(o->layers);
    Particles p = load(o->aggregate);
    const bool temp = o->out.empty();
    const std::string dir =
        temp ? (fs::temp_directory_path() / ("rubble-bench-render-" + std::to_string(getpid())))
                   .string()
             : o->out;
    fs::create_directories(dir);
    const double l0 = load_average();
    const Result png = run(p, layers, w, h, o->frames, true, false, dir);
    const Result mp4 = run(p, layers, w, h, o->frames, false, true, dir);
    const Result both = run(p, layers, w, h, o->frames, true, true, dir);
    const double l1 = load_average();
    if (temp) fs::remove_all(dir);
    if (o->json) {
      std::printf(
          "{\"n\": %zu, \"width\": %d, \"height\": %d, \"layers\": \"%s\", \"frames\": %d, "
          "\"fps_png\": %.2f, \"fps_mp4\": %.2f, \"fps_both\": %.2f, \"cpu_ms_png\": %.1f, "
          "\"cpu_ms_mp4\": %.1f, \"cpu_ms_both\": %.1f, \"load\": [%.2f, %.2f]}\n",
          p.x.size(), w, h, o->layers.c_str(), o->frames, png.fps, mp4.fps, both.fps, png.cpu_ms,
          mp4.cpu_ms, both.cpu_ms, l0, l1);
      return;
    }
    std::printf("N = %zu, layers %s, %dx%d, %d frames each; load average %.2f -> %.2f\n",
                p.x.size(), o->layers.c_str(), w, h, o->frames, l0, l1);
    std::printf("             frames/s  CPU ms/frame (all threads)\n");
    std::printf("  PNG only   %8.1f  %8.1f\n", png.fps, png.cpu_ms);
    std::printf("  MP4 only   %8.1f  %8.1f\n", mp4.fps, mp4.cpu_ms);
    std::printf("  PNG + MP4  %8.1f  %8.1f\n", both.fps, both.cpu_ms);
  });
}

}  // namespace rubble::bench
