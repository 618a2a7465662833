// record_render.cpp — record frames -> layer inputs -> scene -> PNG / MP4.
#include "record_render.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "progress.hpp"
#include "rubble/analysis.hpp"
#include "rubble/error.hpp"
#include "rubble/record.hpp"
#include "rubble/render/image.hpp"
#include "rubble/render/layers.hpp"
#include "rubble/render/renderer.hpp"
#include "rubble/render/video.hpp"

namespace rubble::cli {

void record_frame_stress(const RecordReader& rec, const RecordFrame& f, double scale,
                         QuadronTessellation& scratch, std::vector<double>& out) {
  out.resize(4 * f.x.size());
  if (!f.stress.empty()) {
    for (std::size_t q = 0; q < out.size(); ++q) out[q] = f.stress[q] * scale;
    return;
  }
  if (!rec.fields().contacts) {
    throw Error(rec.path() +
                ": the stress needs stress or contacts in the record (scenario [output] fields)");
  }
  const RecordStatic& st = rec.statics();
  compute_quadrons(f.x, f.y, st.radius, f.contacts, scratch);
  particle_stress({st.radius, st.inertia, f.omega, f.torque, f.contacts}, scratch.area, scale, out);
}

namespace {

namespace fs = std::filesystem;

bool needs(const std::vector<std::string>& layers, std::initializer_list<const char*> names) {
  for (const auto& l : layers) {
    for (const char* n : names) {
      if (l == n) return true;
    }
  }
  return false;
}

// The record's pre-impact Tr(sigma~0), from frame 0.
std::vector<double> pre_impact_trace(const RecordReader& rec, const RecordFrame& f0) {
  QuadronTessellation tess;
  std::vector<double> stress;
  record_frame_stress(rec, f0, 1.0 / rec.meta().units.sigma0, tess, stress);
  std::vector<double> trace(f0.x.size());
  for (std::size_t k = 0; k < trace.size(); ++k) trace[k] = stress[4 * k] + stress[4 * k + 3];
  return trace;
}

std::vector<int> select_frames(const RecordReader& rec, const RenderJob& job) {
  const int count = rec.frame_count();
  std::vector<int> out;
  if (!job.frames.empty()) {
    for (int k : job.frames) {
      if (k < 0 || k >= count) {
        throw Error(rec.path() + ": frame " + std::to_string(k) + " out of range (0.." +
                    std::to_string(count - 1) + ")");
      }
      out.push_back(k);
    }
    return out;
  }
  if (job.taus.empty()) {
    for (int k = 0; k < count; ++k) out.push_back(k);
    return out;
  }
  // Nearest recorded frame for each requested tau.
  std::vector<double> taus(static_cast<std::size_t>(count));
  for (int k = 0; k < count; ++k) {
    taus[static_cast<std::size_t>(k)] = rec.frame(k).time / rec.meta().units.t0;
  }
  for (double t : job.taus) {
    int best = 0;
    for (int k = 1; k < count; ++k) {
      if (std::fabs(taus[static_cast<std::size_t>(k)] - t) <
          std::fabs(taus[static_cast<std::size_t>(best)] - t)) {
        best = k;
      }
    }
    out.push_back(best);
  }
  return out;
}

}  // namespace

RenderOutputs render_record(const std::string& record_path, const RenderJob& job,
                            const std::string& out_dir,
                            const std::function<void(int, int)>& progress) {
  const auto t_start = std::chrono::steady_clock::now();
  const RecordReader rec(record_path);
  const RecordMeta& meta = rec.meta();
  const RecordStatic& st = rec.statics();
  if (rec.frame_count() == 0) throw Error(record_path + ": the record has no frames");
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw Error(out_dir + ": cannot create output folder: " + ec.message());

  const RecordFrame f0 = rec.frame(0);
  std::vector<double> trace0;
  if (needs(job.layers, {"stress0", "chains", "shear12", "shear21"})) {
    trace0 = pre_impact_trace(rec, f0);
  }
  std::vector<std::uint8_t> chain;
  if (!trace0.empty()) chain = render::chain_mask_from_stress0(trace0);

  render::LayerOptions opt;
  opt.width = job.width;
  opt.height = job.height;
  opt.speed_threshold = job.u_threshold;
  opt.stress0_weak = job.stress0_weak;
  opt.stress0_strong = job.stress0_strong;
  std::optional<render::ImpactMark> impact;
  if (auto it = meta.extra.find("impact.target"); it != meta.extra.end()) {
    impact =
        render::ImpactMark{std::stoi(it->second), std::stod(meta.extra.at("impact.direction_x")),
                           std::stod(meta.extra.at("impact.direction_y"))};
  }
  const double scale = 1.0 / meta.units.sigma0;
  const std::vector<int> frames = select_frames(rec, job);

  render::Renderer renderer(job.width, job.height);
  render::VideoWriter video;
  RenderOutputs out;
  if (job.movie) {
    out.movie = (fs::path(out_dir) / (job.name + ".mp4")).string();
    video.open(out.movie, job.width, job.height, job.fps);
  }
  std::vector<double> stress_nd;
  std::vector<render::ContactPair> pairs;
  // The pre-impact state is frame 0 (recorded before the first step).
  const PreImpactFlags pre_flags(f0.contacts);
  std::vector<std::int32_t> pre_coordination(st.radius.size(), 0), coordination;
  for (const Contact& c : f0.contacts) {
    ++pre_coordination[static_cast<std::size_t>(c.i)];
    ++pre_coordination[static_cast<std::size_t>(c.j)];
  }
  for (std::size_t q = 0; q < frames.size(); ++q) {
    const RecordFrame f = rec.frame(frames[q]);
    render::LayerInputs in;
    in.x = f.x;
    in.y = f.y;
    in.radius = st.radius;
    in.vx = f.vx;
    in.vy = f.vy;
    in.stress0 = trace0;
    in.chain = chain;
    if (!f.stress.empty()) {
      stress_nd.resize(f.stress.size());
      for (std::size_t k = 0; k < f.stress.size(); ++k) stress_nd[k] = f.stress[k] * scale;
      in.stress = stress_nd;
    }
    // Failures and scattered particles are the response's: flags a pair
    // already had before the impact, and particles that had no contact
    // then, are not drawn as such (PreImpactFlags, FrameMetrics::scattered).
    pairs.clear();
    for (const Contact& c : f.contacts) pairs.push_back({c.i, c.j, pre_flags.new_flags(c)});
    if (rec.fields().contacts) in.contacts = pairs;
    if (!f.coordination.empty() || rec.fields().contacts) {
      if (!f.coordination.empty()) {
        coordination.assign(f.coordination.begin(), f.coordination.end());
      } else {
        coordination.assign(st.radius.size(), 0);
        for (const Contact& c : f.contacts) {
          ++coordination[static_cast<std::size_t>(c.i)];
          ++coordination[static_cast<std::size_t>(c.j)];
        }
      }
      for (std::size_t k = 0; k < coordination.size() && k < pre_coordination.size(); ++k) {
        if (pre_coordination[k] == 0) coordination[k] = -1;
      }
      in.coordination = coordination;
    }
    in.impact = impact;
    in.tau = f.time / meta.units.t0;
    in.v0 = meta.units.v0;
    const render::Scene scene = build_layers(job.layers, in, opt);
    // One camera for the whole sequence (fitted to the first frame), so the
    // movie does not breathe as particles scatter.
    if (!opt.camera) opt.camera = scene.camera;
    const render::Image& img = renderer.render(scene);
    if (job.png) {
      char name[64];
      std::snprintf(name, sizeof name, "_%04d.png", frames[q]);
      const std::string p = (fs::path(out_dir) / (job.name + name)).string();
      render::write_png(img, p);
      out.pngs.push_back(p);
    }
    if (job.movie) video.add(img);
    ++out.frames;
    if (progress) progress(static_cast<int>(q) + 1, static_cast<int>(frames.size()));
  }
  if (job.movie) video.close();
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return out;
}

RenderOutputs render_record_with_progress(const std::string& label, const std::string& record_path,
                                          const RenderJob& job, const std::string& out_dir) {
  Progress progress(label, 0, ProgressUnit::kFrames);
  const RenderOutputs o = render_record(record_path, job, out_dir, [&](int k, int total) {
    progress.set_total(total);
    progress.update(k, 0);
  });
  char summary[192];
  std::snprintf(summary, sizeof summary, "%s: %d frames in %.1f s", label.c_str(), o.frames,
                o.seconds);
  progress.finish(summary);
  return o;
}

}  // namespace rubble::cli
