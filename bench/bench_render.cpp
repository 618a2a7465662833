// bench_render.cpp — frame cost of the renderer at 1920x1080: layer building,
// OSMesa rendering, and rendering + H.264 encoding, for 3000 particles with
// three layers (the paper's movie: stress0 under speed, plus the impact).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "measure.hpp"
#include "rubble/render/layers.hpp"
#include "rubble/render/renderer.hpp"
#include "rubble/render/video.hpp"

namespace {

using namespace rubble::render;

// 3000 discs on a hexagonal lattice (spacing 10 m, radii 5 and 3.5 m
// alternating, filling ~0.7 like a formed aggregate) with a force-chain-like
// stress0 pattern and a speed pulse that covers about half the particles
// above u_th; `phase` moves the pulse from frame to frame.
struct Frame {
  std::vector<double> x, y, r, vx, vy, s0;
  std::vector<ContactPair> contacts;

  Frame() {
    for (int row = -40; row <= 40 && x.size() < 3000; ++row)
      for (int col = -40; col <= 40; ++col) {
        const double px = 10 * (col + 0.5 * (row & 1)), py = 10 * std::sqrt(3.0) / 2 * row;
        if (std::hypot(px, py) > 300) continue;
        x.push_back(px), y.push_back(py), r.push_back(x.size() % 2 ? 5.0 : 3.5);
      }
    x.resize(3000), y.resize(3000), r.resize(3000);
    vx.resize(3000), vy.resize(3000), s0.resize(3000);
    for (std::size_t i = 0; i < 3000; ++i)
      s0[i] = -150 * std::exp(-std::pow(std::sin(0.05 * x[i] + 0.03 * y[i]), 2) * 8) *
              (1 - std::hypot(x[i], y[i]) / 320);
  }

  LayerInputs inputs(int phase) {
    const double front = 20.0 + 4.0 * phase;
    for (std::size_t i = 0; i < 3000; ++i) {
      const double d = std::hypot(x[i] + 280, y[i]);
      const double u = 10 * std::exp(-std::fabs(d - front) / 40);
      vx[i] = u * (x[i] + 280) / (d + 1e-9), vy[i] = u * y[i] / (d + 1e-9);
    }
    LayerInputs in;
    in.x = x, in.y = y, in.radius = r, in.vx = vx, in.vy = vy, in.stress0 = s0;
    in.impact = ImpactMark{0, 1, 0};
    in.tau = 1e-4 * phase;
    return in;
  }
};

// CPU seconds of the whole process (all threads: llvmpipe's rasteriser and
// x264's encoder threads included). On a loaded machine wall-clock fps drops,
// but CPU time per frame stays a fair measure of the cost: with 2 cores,
// 30 fps needs at most ~66 ms CPU per frame.
using rubble::bench::process_cpu_seconds;

struct CpuMeter {
  double start = process_cpu_seconds();
  void report(benchmark::State& state) const {
    state.counters["fps"] =
        benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
    state.counters["cpu_ms_per_frame"] = 1e3 * (process_cpu_seconds() - start) /
                                         double(std::max<std::int64_t>(1, state.iterations()));
  }
};

const std::vector<std::string> kMovieLayers = {"stress0", "speed", "impact"};
const std::vector<std::string> kArrowLayers = {"stress0", "speed", "velocity"};

void BM_BuildLayers(benchmark::State& state) {
  Frame f;
  LayerOptions o;
  int k = 0;
  const CpuMeter meter;
  for (auto _ : state) benchmark::DoNotOptimize(build_layers(kMovieLayers, f.inputs(k++ % 50), o));
  meter.report(state);
}

void render_loop(benchmark::State& state, const std::vector<std::string>& layers) {
  Frame f;
  LayerOptions o;
  Renderer renderer(o.width, o.height);
  int k = 0;
  const CpuMeter meter;
  for (auto _ : state) {
    const Image& img = renderer.render(build_layers(layers, f.inputs(k++ % 50), o));
    benchmark::DoNotOptimize(img.rgba.data());
  }
  meter.report(state);
}

void BM_Render(benchmark::State& state) {
  render_loop(state, kMovieLayers);
}
void BM_RenderArrows(benchmark::State& state) {
  render_loop(state, kArrowLayers);
}

const char* const kPresets[] = {"ultrafast", "superfast", "veryfast"};

// Render + encode; the argument picks the x264 preset.
void BM_RenderEncode(benchmark::State& state) {
  Frame f;
  LayerOptions o;
  Renderer renderer(o.width, o.height);
  VideoWriter video;
  const std::string path =
      (std::filesystem::temp_directory_path() / "rubble_bench_render.mp4").string();
  VideoOptions vo;
  vo.preset = kPresets[state.range(0)];
  state.SetLabel(vo.preset);
  video.open(path, o.width, o.height, 30, vo);
  int k = 0;
  const CpuMeter meter;
  for (auto _ : state)
    video.add(renderer.render(build_layers(kMovieLayers, f.inputs(k++ % 50), o)));
  // Flushing the encoder's queued frames is part of the cost.
  video.close();
  meter.report(state);
  std::filesystem::remove(path);
}

void BM_EncodeOnly(benchmark::State& state) {
  Frame f;
  LayerOptions o;
  Renderer renderer(o.width, o.height);
  const Image img = renderer.render(build_layers(kMovieLayers, f.inputs(10), o));
  VideoWriter video;
  const std::string path =
      (std::filesystem::temp_directory_path() / "rubble_bench_encode.mp4").string();
  video.open(path, o.width, o.height, 30);
  const CpuMeter meter;
  for (auto _ : state) video.add(img);
  video.close();
  meter.report(state);
  std::filesystem::remove(path);
}

// Wall-clock time: llvmpipe and x264 work on their own threads.
BENCHMARK(BM_BuildLayers)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Render)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3);
BENCHMARK(BM_RenderArrows)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3);
BENCHMARK(BM_EncodeOnly)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3);
BENCHMARK(BM_RenderEncode)
    ->DenseRange(0, 2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(5);

}  // namespace

BENCHMARK_MAIN();
