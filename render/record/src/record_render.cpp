// record_render.cpp — record frames -> layer inputs -> scene -> PNG / MP4.
#include "rubble/render/record_render.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <future>

#include "rubble/analysis.hpp"
#include "rubble/console/progress.hpp"
#include "rubble/error.hpp"
#include "rubble/record.hpp"
#include "rubble/record_analysis.hpp"
#include "rubble/render/frame_pipeline.hpp"
#include "rubble/render/image.hpp"
#include "rubble/render/layers.hpp"

namespace rubble::render {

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

// Which frames get a PNG (by frame index), from the job's choice.
std::vector<bool> png_frames(const RenderSource& src, const RenderJob& job) {
  const auto count = static_cast<int>(src.frame_taus.size());
  std::vector<bool> out(src.frame_taus.size(), false);
  if (!job.png) return out;
  if (!job.frames.empty()) {
    for (int k : job.frames) {
      if (k < 0 || k >= count) {
        throw Error(src.label + ": frame " + std::to_string(k) + " out of range (0.." +
                    std::to_string(count - 1) + ")");
      }
      out[static_cast<std::size_t>(k)] = true;
    }
    return out;
  }
  if (job.taus.empty()) {
    if (job.png_every < 1)
      throw Error("png_every " + std::to_string(job.png_every) + ": must be >= 1");
    for (int k = 0; k < count; k += job.png_every) out[static_cast<std::size_t>(k)] = true;
    return out;
  }
  // Nearest frame for each requested tau (the first of equally near ones).
  for (double t : job.taus) {
    std::size_t best = 0;
    for (std::size_t k = 1; k < src.frame_taus.size(); ++k) {
      if (std::fabs(src.frame_taus[k] - t) < std::fabs(src.frame_taus[best] - t)) best = k;
    }
    if (!src.frame_taus.empty()) out[best] = true;
  }
  return out;
}

}  // namespace

RenderSource render_source_of(const RecordReader& rec) {
  RenderSource s;
  const RecordMeta& meta = rec.meta();
  s.label = rec.path();
  s.units = meta.units;
  if (ImpactRecord im; impact_of(meta, im)) {
    s.impact_target = im.particle;
    s.impact_dx = im.direction[0];
    s.impact_dy = im.direction[1];
  }
  s.radius = rec.statics().radius;
  s.inertia = rec.statics().inertia;
  s.contacts = rec.fields().contacts;
  for (double t : rec.times()) s.frame_taus.push_back(t / meta.units.t0);
  return s;
}

RenderSource render_source_of(const RunPlan& plan, const World& world, const Scenario& sc) {
  RenderSource s;
  s.label = sc.path;
  s.units = plan.units;
  if (plan.has_impact) {
    s.impact_target = plan.impact.target;
    s.impact_dx = plan.impact.direction[0];
    s.impact_dy = plan.impact.direction[1];
  }
  const StateView st = world.state();
  s.radius.assign(st.radius.begin(), st.radius.end());
  s.inertia.assign(st.inertia.begin(), st.inertia.end());
  s.contacts = sc.output.contacts;
  const std::int64_t every = sc.output.every_steps;
  for (std::int64_t k = 0; k < plan.total_steps + every; k += every) {
    const std::int64_t step = std::min(k, plan.total_steps);
    s.frame_taus.push_back(static_cast<double>(step) * plan.dt / plan.units.t0);
    if (step == plan.total_steps) break;
  }
  return s;
}

RenderJob render_job_of(const RenderSpec& r) {
  RenderJob job;
  job.name = r.name;
  job.layers = r.layers;
  job.taus = r.taus;
  job.png_every = r.png_every;
  job.png = r.png;
  job.movie = r.movie;
  job.width = r.width;
  job.height = r.height;
  job.fps = r.fps;
  job.u_threshold = r.u_threshold;
  job.stress0_weak = r.stress0_range[1];
  job.stress0_strong = r.stress0_range[0];
  return job;
}

struct FrameRender::Impl {
  RenderJob job;
  RenderSource src;
  std::string out_dir;
  std::vector<bool> png;
  std::vector<double> trace0;
  std::vector<std::uint8_t> chain;
  LayerOptions opt;
  PreImpactFlags pre_flags;
  std::vector<std::int32_t> pre_coordination, coordination;
  std::vector<double> stress_nd;
  std::vector<ContactPair> pairs;
  std::unique_ptr<FramePipeline> pipeline;
  RenderOutputs out;
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
};

static Scene scene_of(FrameRender::Impl& m, const RecordFrame& f);

static std::string png_path(const FrameRender::Impl& m, std::size_t index) {
  char name[64];
  std::snprintf(name, sizeof name, "_%04zu.png", index);
  return (fs::path(m.out_dir) / (m.job.name + name)).string();
}

// Every file the render would write is looked at before any is: an existing
// one is only replaced when asked to (--force).
static void refuse_existing(const FrameRender::Impl& m, const std::string& out_dir) {
  std::vector<std::string> files;
  if (m.job.movie) files.push_back((fs::path(out_dir) / (m.job.name + ".mp4")).string());
  if (m.job.png) {
    for (std::size_t k = 0; k < m.png.size(); ++k) {
      if (m.png[k]) files.push_back(png_path(m, k));
    }
  }
  std::error_code ec;
  std::size_t existing = 0;
  std::string first;
  for (const std::string& f : files) {
    if (fs::exists(f, ec)) {
      if (existing++ == 0) first = f;
    }
  }
  if (existing > 0) {
    throw Error(first + ": exists" +
                (existing > 1 ? " (and " + std::to_string(existing - 1) + " more of this render)"
                              : std::string()) +
                "; pass --force to replace it, or choose another --out or --name");
  }
}

FrameRender::FrameRender(const RenderJob& job, RenderSource source, const RecordFrame& f0,
                         const std::string& out_dir)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.job = job;
  m.src = std::move(source);
  m.out_dir = out_dir;
  m.png = png_frames(m.src, job);
  std::error_code ec;
  if (!job.overwrite) refuse_existing(m, out_dir);
  fs::create_directories(out_dir, ec);
  if (ec) throw Error(out_dir + ": cannot create output folder: " + ec.message());
  // The pipeline (GL context, shaders, encoder) starts on its own thread
  // while this one computes the pre-impact stress: start-up work overlaps.
  PipelineOptions po;
  po.width = job.width;
  po.height = job.height;
  po.fps = job.fps;
  if (job.movie) m.out.movie = po.movie = (fs::path(out_dir) / (job.name + ".mp4")).string();
  std::future<std::unique_ptr<FramePipeline>> pipeline =
      std::async(std::launch::async, [po] { return std::make_unique<FramePipeline>(po); });
  // The pre-impact Tr(sigma~0), from frame 0.
  if (needs(job.layers, {"stress0", "chains", "shear12", "shear21"})) {
    QuadronTessellation tess;
    std::vector<double> s;
    recorded_stress(m.src.label, m.src.contacts, m.src.radius, m.src.inertia, f0,
                    1.0 / m.src.units.sigma0, tess, s);
    m.trace0.resize(f0.x.size());
    for (std::size_t k = 0; k < m.trace0.size(); ++k) m.trace0[k] = s[4 * k] + s[4 * k + 3];
    m.chain = chain_mask_from_stress0(m.trace0);
  }
  m.opt.width = job.width;
  m.opt.height = job.height;
  m.opt.speed_threshold = job.u_threshold;
  m.opt.stress0_weak = job.stress0_weak;
  m.opt.stress0_strong = job.stress0_strong;
  m.pre_flags = PreImpactFlags(f0.contacts);
  m.pre_coordination.assign(m.src.radius.size(), 0);
  for (const Contact& c : f0.contacts) {
    ++m.pre_coordination[static_cast<std::size_t>(c.i)];
    ++m.pre_coordination[static_cast<std::size_t>(c.j)];
  }
  // One camera for every frame, fitted to frame 0: the movie does not
  // breathe as particles scatter, and a frame looks the same whichever
  // frames are rendered with it (live during a run or from the record).
  m.opt.camera = scene_of(m, f0).camera;
  m.pipeline = pipeline.get();
}

FrameRender::~FrameRender() = default;

bool FrameRender::wanted(int index) const {
  const auto k = static_cast<std::size_t>(index);
  return impl_->job.movie || (k < impl_->png.size() && impl_->png[k]);
}

// The frame's scene, with the render's camera once it is set.
static Scene scene_of(FrameRender::Impl& m, const RecordFrame& f) {
  const double scale = 1.0 / m.src.units.sigma0;
  LayerInputs in;
  in.x = f.x;
  in.y = f.y;
  in.radius = m.src.radius;
  in.vx = f.vx;
  in.vy = f.vy;
  in.stress0 = m.trace0;
  in.chain = m.chain;
  if (!f.stress.empty()) {
    m.stress_nd.resize(f.stress.size());
    for (std::size_t k = 0; k < f.stress.size(); ++k) m.stress_nd[k] = f.stress[k] * scale;
    in.stress = m.stress_nd;
  }
  // Failures and scattered particles are the response's: flags a pair
  // already had before the impact, and particles that had no contact
  // then, are not drawn as such (PreImpactFlags, FrameMetrics::scattered).
  m.pairs.clear();
  for (const Contact& c : f.contacts) m.pairs.push_back({c.i, c.j, m.pre_flags.new_flags(c)});
  if (m.src.contacts) in.contacts = m.pairs;
  if (!f.coordination.empty() || m.src.contacts) {
    if (!f.coordination.empty()) {
      m.coordination.assign(f.coordination.begin(), f.coordination.end());
    } else {
      m.coordination.assign(m.src.radius.size(), 0);
      for (const Contact& c : f.contacts) {
        ++m.coordination[static_cast<std::size_t>(c.i)];
        ++m.coordination[static_cast<std::size_t>(c.j)];
      }
    }
    for (std::size_t k = 0; k < m.coordination.size() && k < m.pre_coordination.size(); ++k) {
      if (m.pre_coordination[k] == 0) m.coordination[k] = -1;
    }
    in.coordination = m.coordination;
  }
  if (m.src.impact_target) {
    in.impact = ImpactMark{*m.src.impact_target, m.src.impact_dx, m.src.impact_dy};
  }
  in.tau = f.time / m.src.units.t0;
  in.v0 = m.src.units.v0;
  return build_layers(m.job.layers, in, m.opt);
}

void FrameRender::add(int index, const RecordFrame& f) {
  Impl& m = *impl_;
  if (!wanted(index)) return;
  Scene scene = scene_of(m, f);
  std::string png;
  const auto k = static_cast<std::size_t>(index);
  if (k < m.png.size() && m.png[k]) {
    png = png_path(m, k);
    m.out.pngs.push_back(png);
  }
  m.pipeline->submit(std::move(scene), png, m.job.movie);
  ++m.out.frames;
}

RenderOutputs FrameRender::finish() {
  Impl& m = *impl_;
  m.pipeline->finish();
  m.out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - m.start).count();
  return m.out;
}

RenderOutputs render_record(const std::string& record_path, const RenderJob& job,
                            const std::string& out_dir,
                            const std::function<void(int, int)>& progress) {
  const auto t_start = std::chrono::steady_clock::now();
  const RecordReader rec(record_path);
  if (rec.frame_count() == 0) throw Error(record_path + ": the record has no frames");
  FrameRender fr(job, render_source_of(rec), rec.frame(0), out_dir);
  std::vector<int> frames;
  for (int k = 0; k < rec.frame_count(); ++k) {
    if (fr.wanted(k)) frames.push_back(k);
  }
  for (std::size_t q = 0; q < frames.size(); ++q) {
    fr.add(frames[q], rec.frame(frames[q]));
    if (progress) progress(static_cast<int>(q) + 1, static_cast<int>(frames.size()));
  }
  RenderOutputs out = fr.finish();
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return out;
}

RenderOutputs render_record_with_progress(const std::string& label, const std::string& record_path,
                                          const RenderJob& job, const std::string& out_dir) {
  console::Progress progress(label, 0, console::ProgressUnit::kFrames);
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

}  // namespace rubble::render
