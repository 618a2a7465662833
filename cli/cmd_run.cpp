// cmd_run.cpp — `rubble run`: a scenario end to end (formation or aggregate,
// impact, stepping, HDF5 record, renders).
#include <algorithm>
#include <chrono>
#include <cinttypes>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "rubble/console/progress.hpp"
#include "rubble/console/validate.hpp"
#include "rubble/error.hpp"
#include "rubble/folder_lock.hpp"
#include "rubble/render/record_render.hpp"
#include "rubble/runner.hpp"

namespace rubble::cli {

namespace {

const char* gravity_text(const Effects& e) {
  if (e.gravity == GravityMode::kNone) return "none";
  if (e.gravity == GravityMode::kUniform) return "uniform";
  return e.gravity_method == GravityMethod::kTree ? "self (Barnes-Hut tree)" : "self (direct)";
}

void explain(const Scenario& sc, int threads) {
  std::printf("scenario %s (%s)\n", sc.name.c_str(), sc.path.c_str());
  if (!(sc.run.duration_t0 > 0 || sc.run.duration_s > 0)) {
    throw Error(sc.path + ": [run] give duration_t0 or duration_s");
  }
  if (sc.particles.aggregate.empty()) {
    // dt, units and steps depend on the aggregate the formation would make:
    // explaining must not take the minutes forming it takes.
    std::printf("particles: %d, %s distribution, formed by gravitational collapse first\n",
                sc.particles.count, sc.particles.distribution.c_str());
    std::printf(
        "  dt, units, steps and frames follow from the formed aggregate: form it with\n"
        "  `rubble form %s -o AGG.h5`, then set [particles] aggregate = \"AGG.h5\"\n"
        "  and explain again\n",
        sc.path.c_str());
    return;
  }
  World w =
      initial_world(sc, threads, [](const std::string& m) { std::printf("  %s\n", m.c_str()); });
  const RunPlan plan = plan_run(sc, w, threads);
  const Effects& e = sc.effects;
  std::printf("effects in the step:\n");
  std::printf("  contacts        %s\n", e.contacts ? "Hertz normal + dashpot" : "off");
  std::printf("  friction        %s\n",
              e.contacts && e.friction ? "Mindlin-Deresiewicz, Coulomb cap" : "off");
  std::printf("  rolling         %s\n", e.contacts && e.rolling ? "spring-dashpot, capped" : "off");
  std::printf("  failure flags   %s\n", e.track_failures ? "recorded" : "off");
  std::printf("  gravity         %s", gravity_text(e));
  if (e.gravity == GravityMode::kSelf && e.gravity_method == GravityMethod::kTree) {
    std::printf(", theta = %.2f", e.tree_theta);
  }
  if (e.gravity == GravityMode::kSelf) std::printf(", refreshed every %d step(s)", e.gravity_every);
  std::printf("\n  viscous drag    %s\n", e.viscous_damping > 0 ? "on" : "off");
  std::printf("time step:\n  dt = %.4g s = %.4g t0, from %s\n", plan.dt, plan.dt / plan.units.t0,
              plan.dt_source.c_str());
  std::printf("  %.1f steps per collision of the lightest pair at the impact speed%s\n",
              plan.steps_per_collision, plan.steps_per_collision < 30 ? "  (warning: < 30)" : "");
  std::printf("units: l0 = %.4g m, t0 = %.4g s, v0 = %.4g m/s, sigma0 = %.4g N/m\n", plan.units.l0,
              plan.units.t0, plan.units.v0, plan.units.sigma0);
  if (plan.has_impact) std::printf("impact: %s\n", plan.impact.description.c_str());
  std::printf("steps: %" PRId64 " (%.4g s = %.4g t0)\n", plan.total_steps,
              static_cast<double>(plan.total_steps) * plan.dt,
              static_cast<double>(plan.total_steps) * plan.dt / plan.units.t0);
  std::printf("output: a frame every %d steps (%" PRId64 " frames)", sc.output.every_steps,
              planned_frames(plan.total_steps, sc.output.every_steps));
  std::printf(", fields:%s%s%s\n", sc.output.contacts ? " contacts" : "",
              sc.output.stress ? " stress (quadrons + eq. 3 at each frame)" : "",
              sc.output.coordination ? " coordination" : "");
  for (const RenderSpec& r : sc.renders) {
    std::string layers;
    for (const auto& l : r.layers) layers += (layers.empty() ? "" : ",") + l;
    std::string pngs = "no PNG";
    if (r.png) {
      pngs = !r.taus.empty()   ? "PNG at " + std::to_string(r.taus.size()) + " taus"
             : r.png_every > 1 ? "PNG every " + std::to_string(r.png_every) + " frames"
                               : "PNG every frame";
    }
    std::printf("render %s: layers %s, %s%s, %dx%d, drawn while stepping\n", r.name.c_str(),
                layers.c_str(), pngs.c_str(), r.movie ? " + MP4 of every frame" : "", r.width,
                r.height);
  }
  // Calibrate: time a few steps of this very world.
  w.set_dt(plan.dt);
  w.set_threads(plan.threads);
  w.step(5);
  const auto t0 = std::chrono::steady_clock::now();
  const int n = 50;
  w.step(n);
  const double per =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / n;
  std::printf("estimate: %.3g ms per step on %d thread(s) -> %.1f s of stepping\n", 1e3 * per,
              plan.threads, per * static_cast<double>(plan.total_steps));
}

// Step threads of a run whose renders draw while it steps: all cores but
// one (at least one).
int live_render_step_threads() {
  return std::max(1, all_cores() - 1);
}

void print_outputs(const render::RenderOutputs& o) {
  if (!o.pngs.empty())
    std::printf("frames: %s ... (%zu PNG)\n", o.pngs.front().c_str(), o.pngs.size());
  if (!o.movie.empty()) std::printf("movie:  %s\n", o.movie.c_str());
}

// The scenario's renders fed frame by frame during the run. A render that
// fails (e.g. a full disk) is dropped with its error kept, so the run and
// the other renders go on; finish() reports it and fails the command.
class LiveRenders {
 public:
  LiveRenders(const Scenario& sc, std::string dir, bool force)
      : sc_(sc), dir_(std::move(dir)), force_(force) {}

  std::function<void(const RunPlan&, const World&, const RecordFrame&)> callback() {
    return [this](const RunPlan& plan, const World& w, const RecordFrame& f) { add(plan, w, f); };
  }

  void finish() {
    for (std::size_t k = 0; k < renders_.size(); ++k) {
      if (!renders_[k]) continue;
      try {
        const render::RenderOutputs o = renders_[k]->finish();
        std::fprintf(stderr, "render %s: %d frames (while stepping), done %.1f s after the start\n",
                     sc_.renders[k].name.c_str(), o.frames, o.seconds);
        print_outputs(o);
      } catch (const std::exception& e) {
        errors_ += std::string(errors_.empty() ? "" : "\n") + e.what();
      }
      renders_[k].reset();
    }
    if (!errors_.empty()) throw Error(errors_);
  }

 private:
  void add(const RunPlan& plan, const World& w, const RecordFrame& f) {
    if (index_ == 0) {
      for (const RenderSpec& r : sc_.renders) {
        try {
          render::RenderJob job = render::render_job_of(r);
          job.overwrite = force_;
          renders_.push_back(std::make_unique<render::FrameRender>(
              job, render::render_source_of(plan, w, sc_), f, dir_));
        } catch (const std::exception& e) {
          errors_ +=
              std::string(errors_.empty() ? "" : "\n") + "render " + r.name + ": " + e.what();
          renders_.push_back(nullptr);
        }
      }
    }
    for (std::size_t k = 0; k < renders_.size(); ++k) {
      if (!renders_[k]) continue;
      try {
        renders_[k]->add(index_, f);
      } catch (const std::exception& e) {
        errors_ += std::string(errors_.empty() ? "" : "\n") + "render " + sc_.renders[k].name +
                   ": " + e.what();
        renders_[k].reset();
      }
    }
    ++index_;
  }

  const Scenario& sc_;
  std::string dir_;
  bool force_ = false;
  std::vector<std::unique_ptr<render::FrameRender>> renders_;
  std::string errors_;
  int index_ = 0;
};

}  // namespace

void add_run_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("run", "Run a scenario: impact, record (HDF5) and renders");
  struct Options {
    std::string scenario, out, resume, from;
    std::vector<std::string> sets;
    bool force = false, hash = false, explain = false, no_render = false;
    int threads = 0;
    std::int64_t max_steps = -1, frame = -1;
  };
  auto opt = std::make_shared<Options>();
  cmd->add_option("scenario", opt->scenario, "Scenario file (.toml)")->required();
  cmd->add_option("-o,--output", opt->out, "Output folder (default: out/<scenario name>)");
  cmd->add_flag("--force", opt->force, "Replace existing outputs");
  cmd->add_option("--set", opt->sets,
                  "Override a scenario key: table.key=value (a TOML value; repeatable)")
      ->allow_extra_args(false);
  cmd->add_option("--threads", opt->threads,
                  "Worker threads (default: the scenario's, or all cores)")
      ->check(console::integer_in(0, kMaxThreads));
  cmd->add_option("--resume", opt->resume, "Continue RECORD.h5 from its last checkpoint");
  cmd->add_option("--from", opt->from,
                  "Start a new run (in its own -o folder) from frame --frame of this record");
  cmd->add_option("--frame", opt->frame,
                  "With --from: the frame to start from (one the record keeps the state of: "
                  "[output] checkpoint_frames, or its last)")
      ->check(console::integer_in(0, 1'000'000'000));
  cmd->add_flag("--hash", opt->hash,
                "Print 'state-hash <hex>' of the final state as the last line");
  cmd->add_flag("--explain", opt->explain, "Print what would run, without running");
  cmd->add_flag("--no-render", opt->no_render, "Skip the renders the scenario requests");
  cmd->add_option("--max-steps", opt->max_steps,
                  "Stop after this many steps (leaves a resumable record)")
      ->check(console::integer_in(0, kMaxRunSteps));
  cmd->callback([opt] {
    const Scenario sc = load_scenario(opt->scenario, opt->sets);
    // The renders run while the world steps: each recorded frame goes to
    // the renders' frame pipelines, which draw and encode on worker threads.
    // A resumed or shortened run renders from the record afterwards (or not
    // at all), as the frames before the resume are not stepped again.
    const bool render = !opt->no_render && !sc.renders.empty();
    const bool live = render && opt->resume.empty() && opt->from.empty() && opt->max_steps < 0;
    // Beside live renders the step leaves them a core unless told otherwise
    // (results do not depend on the thread count): stepping on every core,
    // the step's barriers wait for the threads the renderer has taken
    // (bench/results/bench_render.txt).
    const int threads = live && opt->threads == 0 && sc.run.threads == 0
                            ? live_render_step_threads()
                            : opt->threads;
    if (opt->explain) {
      explain(sc, threads);
      return;
    }
    RunOptions ro;
    ro.out_dir = opt->out;
    ro.overwrite = opt->force;
    ro.threads = threads;
    ro.resume = opt->resume;
    ro.from_record = opt->from;
    ro.from_frame = opt->frame;
    if (!opt->from.empty() && opt->frame < 0) {
      throw Error("--from " + opt->from + ": give the frame to start from with --frame K");
    }
    ro.max_steps = opt->max_steps;
    ro.log = [](const std::string& m) { std::fprintf(stderr, "%s\n", m.c_str()); };
    std::unique_ptr<console::Progress> progress;
    ro.progress = [&progress](std::int64_t k, std::int64_t total, double t) {
      if (!progress) progress = std::make_unique<console::Progress>("run", total);
      progress->update(k, t);
    };
    LiveRenders renders(
        sc, opt->out.empty() ? (std::filesystem::path("out") / sc.name).string() : opt->out,
        opt->force);
    if (live) ro.on_frame = renders.callback();
    const RunResult res = run_scenario(sc, ro);
    if (progress) progress->finish(res.steps, static_cast<double>(res.steps) * res.plan.dt);
    std::printf("record: %s\n", res.record_path.c_str());
    if (!res.xmf_path.empty() && std::filesystem::exists(res.xmf_path)) {
      std::printf("xdmf:   %s\n", res.xmf_path.c_str());
    }
    const bool finished = res.steps >= res.plan.total_steps;
    if (live) {
      renders.finish();
    } else if (finished && render) {
      const std::string dir = std::filesystem::path(res.record_path).parent_path().string();
      const FolderLock lock(dir.empty() ? "." : dir);
      for (const RenderSpec& r : sc.renders) {
        // A resumed run's renders are its own outputs (none were drawn while
        // it stepped): replaced; a fresh run replaces only with --force.
        render::RenderJob job = render::render_job_of(r);
        job.overwrite = opt->force || !opt->resume.empty();
        print_outputs(
            render::render_record_with_progress("render " + r.name, res.record_path, job, dir));
      }
    }
    if (opt->hash) std::printf("state-hash %016" PRIx64 "\n", res.state_hash);
  });
}

}  // namespace rubble::cli
