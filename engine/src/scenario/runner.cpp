// runner.cpp — a scenario end to end into an HDF5 record (rubble/runner.hpp).
#include "rubble/runner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <thread>

#include "rubble/analysis.hpp"
#include "rubble/error.hpp"
#include "rubble/folder_lock.hpp"
#include "rubble/material.hpp"
#include "rubble/record.hpp"
#include "rubble/world_analysis.hpp"

namespace rubble {

namespace {

namespace fs = std::filesystem;

// Output paths must be usable before a formation runs: each component
// within NAME_MAX, the whole within PATH_MAX (a longer one otherwise ends
// in a filesystem exception far from its cause).
void check_path(const fs::path& p, const char* what) {
  if (p.string().size() > 4000) {
    throw Error(std::string(what) + " is " + std::to_string(p.string().size()) +
                " characters long; at most 4000 are accepted");
  }
  for (const fs::path& part : p) {
    if (part.string().size() > 255) {
      throw Error(std::string(what) + ": the name '" + part.string().substr(0, 40) +
                  "...' is longer than 255 characters");
    }
  }
}

int resolve_threads(const Scenario& sc, int requested) {
  if (requested < 0 || requested > kMaxThreads) {
    throw Error("--threads " + std::to_string(requested) + ": must be in [1, " +
                std::to_string(kMaxThreads) + "] (0 or absent: the scenario's, else all cores)");
  }
  if (requested > 0) return requested;
  if (sc.run.threads > 0) return sc.run.threads;
  return all_cores();
}

std::string fmt(const char* f, double v) {
  char b[128];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

double get_extra(const RecordMeta& m, const std::string& key) {
  auto it = m.extra.find(key);
  if (it == m.extra.end())
    throw Error("record lacks attribute extra." + key + " (not a run record?)");
  return std::stod(it->second);
}

// The contact kernel stops a run at overlaps beyond 10% of the smaller
// radius (contact_kernel.hpp, max_overlap_fraction).
constexpr double kMaxImpactOverlap = 0.1;

// dt, its drag stability and the derived counts, before anything runs.
void check_plan_dt(const Scenario& sc, const RunPlan& plan, const std::string& key, double t_c) {
  if (!(std::isfinite(plan.dt) && plan.dt > 0)) {
    throw Error(sc.path + ": " + key +
                fmt(" gives dt = %.4g s, which is not a positive number", plan.dt) +
                fmt(" (lightest pair's Hertz time %.4g s)", t_c));
  }
  // The drag is integrated explicitly in the two velocity kicks, the
  // closing kick's force taken at the half-step velocity: the half-step
  // velocities then follow v' = (1 - c*dt) v, stable for c*dt < 2 but
  // reversing sign every step above 1 (no physical drag does that), so
  // c*dt >= 1 is refused. viscous_damping = 1e6 with dt ~ 1e-3 s gave
  // 1e163 m/s and then NaN.
  const double c = sc.effects.viscous_damping;
  if (c * plan.dt >= 1.0) {
    throw Error(sc.path + fmt(": [effects] viscous_damping = %.4g 1/s", c) +
                fmt(" with dt = %.4g s (", plan.dt) + key +
                fmt(") gives c*dt = %.4g >= 1: the explicit drag reverses the velocities (and "
                    "diverges above 2); ",
                    c * plan.dt) +
                fmt("lower viscous_damping or use dt < %.4g s", 1.0 / c));
  }
}

// A diverged integration is stopped where it is detected instead of
// filling the record with 1e163 and NaN: the frames before it and the last
// checkpoint stay, resumable.
void check_finite(const World& w) {
  constexpr double kMaxSpeed = 1e8;  // m/s: far beyond any impact the model describes
  const StateView s = w.state();
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double v2 = s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i];
    if (!(v2 <= kMaxSpeed * kMaxSpeed) || !std::isfinite(s.x[i]) || !std::isfinite(s.y[i]) ||
        !std::isfinite(s.omega[i])) {
      char b[400];
      std::snprintf(b, sizeof b,
                    "step %lld: particle %zu has speed %.3g m/s at (%.3g, %.3g) m: the "
                    "integration diverged (dt = %.3g s too large for the forces, or a drag "
                    "c*dt near 1); the record keeps the frames before it",
                    static_cast<long long>(w.step_count()), i, std::sqrt(v2), s.x[i], s.y[i],
                    w.def().dt);
      throw Error(b);
    }
  }
}

// A scenario may only change the keys that leave the physics alone when it
// continues a record (--resume, --from).
void check_same_physics(const Scenario& sc, const RecordMeta& m, const std::string& p,
                        const char* how) {
  const std::vector<std::string> changed = physics_differences(m.scenario_text, sc.text);
  if (changed.empty()) return;
  std::string keys;
  for (const std::string& k : changed) keys += (keys.empty() ? "" : ", ") + k;
  throw Error(sc.path + ": differs from the scenario " + p +
              " was run with in keys that change its physics: " + keys +
              " (only [output] every_steps / checkpoint_every_steps / checkpoint_frames, "
              "[[render]], [analysis], [run] threads and the description may change on " +
              how + ")");
}

// The plan the record's run fixed: units, steps, impact, dt, fields.
RunPlan plan_of_record(const RecordReader& reader) {
  RunPlan plan;
  const RecordMeta& m = reader.meta();
  plan.units = m.units;
  plan.total_steps = static_cast<std::int64_t>(get_extra(m, "total_steps"));
  ImpactRecord applied;
  plan.has_impact = impact_of(m, applied);
  if (plan.has_impact) {
    plan.impact.target = applied.particle;
    plan.impact.direction[0] = applied.direction[0];
    plan.impact.direction[1] = applied.direction[1];
    plan.impact.speed = applied.speed;
    plan.impact.u_impact = applied.u_impact;
    plan.impact.description = applied.description;
  }
  plan.dt = m.world.dt;
  plan.compute_stress = reader.fields().stress;
  return plan;
}

// --from RECORD --frame K: the source checked and its frame K loaded, all
// before the new folder is touched.
std::string check_restart_source(const Scenario& sc, const RunOptions& opt, const fs::path& dir) {
  const std::string& src = opt.from_record;
  check_path(src, "--from");
  std::error_code ec;
  if (!fs::is_regular_file(src, ec)) throw Error("--from " + src + ": no such record file");
  if (opt.from_frame < 0) {
    throw Error("--from " + src + ": give the frame to start from with --frame K (K >= 0)");
  }
  const fs::path sdir =
      fs::path(src).parent_path().empty() ? fs::path(".") : fs::path(src).parent_path();
  if (fs::exists(dir, ec) && fs::equivalent(dir, sdir, ec)) {
    throw Error("--from " + src + ": the new run needs its own output folder, not " + dir.string() +
                " (the record's); give another -o");
  }
  const RecordReader reader(src);
  check_same_physics(sc, reader.meta(), src, "--from");
  const std::int64_t k = opt.from_frame;
  if (k >= reader.frame_count()) {
    throw Error("--frame " + std::to_string(k) + ": out of range, " + src + " holds " +
                std::to_string(reader.frame_count()) + " frames (0.." +
                std::to_string(reader.frame_count() - 1) + ")");
  }
  const std::vector<int> ok = reader.restart_frames();
  if (!std::binary_search(ok.begin(), ok.end(), static_cast<int>(k))) {
    std::string list;
    for (int f : ok) list += (list.empty() ? "" : ", ") + std::to_string(f);
    throw Error("--frame " + std::to_string(k) + ": " + src +
                " keeps no restartable state at frame " + std::to_string(k) + " (it keeps " +
                (list.empty() ? std::string("none") : "frames " + list) +
                "); run the original scenario with [output] checkpoint_frames = [" +
                std::to_string(k) + "] to restart there");
  }
  return src;
}

}  // namespace

int all_cores() {
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

World initial_world(const Scenario& sc, int threads,
                    const std::function<void(const std::string&)>& log) {
  const int t = resolve_threads(sc, threads);
  if (!sc.particles.aggregate.empty()) {
    World w = load_checkpoint(sc.particles.aggregate, t);
    if (sc.material_given) w.set_material(sc.material);
    w.set_effects(sc.effects);
    w.set_threads(t);
    if (log)
      log("aggregate: " + sc.particles.aggregate + " (" + std::to_string(w.size()) + " particles)");
    return w;
  }
  FormationReport report;
  World w = form_aggregate(sc, t, report, [&](const FormationStatus& st) {
    if (log && st.step % 20000 == 0) {
      char b[200];
      std::snprintf(b, sizeof b, "formation %s: step %lld, KE/|U0| = %.2e, stable %lld",
                    st.phase.c_str(), static_cast<long long>(st.step), st.ke_ratio,
                    static_cast<long long>(st.stable_for));
      log(b);
    }
  });
  if (log) {
    for (const std::string& l : report.log) log("formation " + l);
  }
  w.set_effects(sc.effects);
  return w;
}

RunPlan plan_run(const Scenario& sc, const World& w, int threads) {
  RunPlan plan;
  plan.threads = resolve_threads(sc, threads);
  const StateView s = w.state();
  if (s.size() == 0) throw Error(sc.path + ": [particles]: the aggregate holds no particles");
  try {
    plan.units = compute_units(s.x, s.y, s.radius, s.mass, w.def().gravitational_constant);
  } catch (const Error& e) {
    throw Error(sc.path +
                ": [particles]: the units of the paper (l0, g_bar, t0 = sqrt(l0/g_bar)) " +
                "cannot be computed for these particles (" + e.what() + ")");
  }
  plan.aggregate =
      sc.particles.aggregate.empty() ? "formed from [particles]" : sc.particles.aggregate;
  if (sc.impact.enabled) {
    plan.impact = plan_impact(sc.impact, w, plan.units);
    plan.has_impact = true;
  }
  const double r_min = *std::min_element(s.radius.begin(), s.radius.end());
  // Collisions to resolve: at the impact speed, or at one velocity unit.
  const double v_ref = plan.has_impact ? plan.impact.speed : plan.units.v0;
  const double t_c = hertz_contact_time(w.def().material, r_min, r_min, v_ref);
  if (plan.has_impact) {
    // The struck particle meets its neighbours at about the impact speed:
    // beyond the contact model's overlap limit no dt can run it.
    const double r_t = s.radius[static_cast<std::size_t>(plan.impact.target)];
    const double peak = hertz_max_overlap(w.def().material, r_t, r_min, plan.impact.speed);
    if (peak > kMaxImpactOverlap * std::min(r_t, r_min)) {
      throw Error(
          sc.path + fmt(": [impact] u_impact = %.4g", plan.impact.u_impact) +
          fmt(" (%.4g m/s): a Hertz collision at this speed overlaps by", plan.impact.speed) +
          fmt(" %.3g%% of the smaller radius, beyond the contact model's",
              100 * peak / std::min(r_t, r_min)) +
          fmt(" %.0f%% limit, at any dt; lower u_impact", 100 * kMaxImpactOverlap));
    }
  }
  const RunSpec& r = sc.run;
  std::string dt_key;
  if (r.dt_s > 0) {
    plan.dt = r.dt_s;
    plan.dt_source = fmt("dt_s = %.4g s", r.dt_s);
    dt_key = "[run] dt_s";
  } else if (r.dt_t0 > 0) {
    plan.dt = r.dt_t0 * plan.units.t0;
    plan.dt_source = fmt("dt_t0 = %.4g", r.dt_t0);
    dt_key = "[run] dt_t0";
  } else {
    const bool given = r.dt_hertz_fraction > 0;
    const double f = given ? r.dt_hertz_fraction : kDefaultDtHertzFraction;
    plan.dt = f * t_c;
    plan.dt_source = fmt(given ? "dt_hertz_fraction = %.4g of the lightest pair's Hertz time"
                               : "dt_hertz_fraction = %.4g of the lightest pair's Hertz time "
                                 "(default)",
                         f);
    dt_key = given ? "[run] dt_hertz_fraction" : "[run] dt_hertz_fraction (default)";
  }
  check_plan_dt(sc, plan, dt_key, t_c);
  plan.steps_per_collision = t_c / plan.dt;
  double duration = r.duration_s;
  std::string duration_key = "[run] duration_s";
  if (r.duration_t0 > 0) {
    duration = r.duration_t0 * plan.units.t0;
    duration_key = "[run] duration_t0";
  }
  if (!(duration > 0)) throw Error(sc.path + ": [run] give duration_t0 or duration_s");
  const double steps = std::ceil(duration / plan.dt - 1e-9);
  if (!(steps <= static_cast<double>(kMaxRunSteps))) {
    throw Error(sc.path + ": " + duration_key + fmt(": %.4g s", duration) +
                fmt(" at dt = %.4g s", plan.dt) + " (" + dt_key + ")" +
                fmt(" is %.4g steps", steps) +
                fmt("; at most %.0f are accepted", static_cast<double>(kMaxRunSteps)));
  }
  plan.total_steps = std::max<std::int64_t>(1, static_cast<std::int64_t>(steps));
  plan.compute_stress = sc.output.stress;
  return plan;
}

std::int64_t planned_frames(std::int64_t total_steps, std::int64_t every) {
  // Frame 0, every multiple of the cadence, and the last step if it is not
  // one (run_scenario appends it).
  return total_steps / every + 1 + (total_steps % every != 0 ? 1 : 0);
}

RunResult run_scenario(const Scenario& sc, const RunOptions& opt) {
  const auto wall0 = std::chrono::steady_clock::now();
  auto log = [&](const std::string& m) {
    if (opt.log) opt.log(m);
  };
  RunResult res;
  const FrameFields fields{sc.output.contacts, sc.output.stress, sc.output.coordination};
  (void)resolve_threads(sc, opt.threads);  // a bad --threads fails before anything
  if (!(sc.run.duration_t0 > 0 || sc.run.duration_s > 0)) {
    throw Error(sc.path + ": [run] give duration_t0 or duration_s");  // before any formation
  }

  std::optional<RecordWriter> rec;
  std::optional<World> world;
  std::optional<FolderLock> lock;
  // A new record's folder (-o, default out/<name>), checked; open_folder()
  // creates and locks it before anything in it is looked at (a formation
  // can take minutes; a second run, --force or not, must not start
  // meanwhile).
  const auto new_folder = [&] {
    const fs::path dir = opt.out_dir.empty() ? fs::path("out") / sc.name : fs::path(opt.out_dir);
    check_path(dir, "the output folder");
    return dir;
  };
  const auto open_folder = [&](const fs::path& dir) {
    res.record_path = (dir / "record.h5").string();
    res.xmf_path = (dir / "record.xmf").string();
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) throw Error(dir.string() + ": cannot create output folder: " + ec.message());
    lock.emplace(dir.string());
  };
  RunPlan plan;
  std::int64_t recorded_every_steps = sc.output.every_steps;
  if (!opt.resume.empty() && !opt.from_record.empty()) {
    throw Error(
        "--resume and --from: give one (--resume continues a record in place, --from "
        "starts a new one from a frame of it)");
  }
  if (opt.from_frame >= 0 && opt.from_record.empty()) {
    throw Error("--frame " + std::to_string(opt.from_frame) + ": needs --from RECORD");
  }
  if (!opt.resume.empty()) {
    // The record continues in its own folder; -o may only repeat it.
    std::string given = opt.resume;
    check_path(given, "--resume");
    if (given.ends_with(".partial")) given.resize(given.size() - std::string(".partial").size());
    const fs::path rdir =
        fs::path(given).parent_path().empty() ? fs::path(".") : fs::path(given).parent_path();
    std::error_code ec;
    if (!opt.out_dir.empty() && !fs::equivalent(fs::path(opt.out_dir), rdir, ec)) {
      throw Error("-o " + opt.out_dir + " with --resume " + opt.resume +
                  ": a record is resumed in its own folder (" + rdir.string() +
                  "); drop -o or give that folder");
    }
    if (!fs::is_directory(rdir, ec))
      throw Error(opt.resume + ": no such record (no folder " + rdir.string() + ")");
    lock.emplace(rdir.string());
    const bool finished = !fs::exists(given + ".partial", ec);
    // The plan was fixed by the interrupted run: read it from the record.
    {
      const std::string p = finished ? given : given + ".partial";
      if (!fs::exists(p, ec)) throw Error(given + ": no such record (nor " + given + ".partial)");
      RecordReader reader(p);
      const RecordMeta& m = reader.meta();
      check_same_physics(sc, m, p, "--resume");
      plan = plan_of_record(reader);
      recorded_every_steps = recorded_output_every_steps(m.scenario_text);
      if (finished && reader.has_checkpoint()) {
        World done = reader.load_checkpoint(resolve_threads(sc, opt.threads));
        if (done.step_count() >= plan.total_steps) {
          // Nothing left to run: the record is not touched at all.
          log(given + " is complete (step " + std::to_string(done.step_count()) + ")");
          plan.threads = done.def().threads;
          res.plan = plan;
          res.record_path = given;
          res.xmf_path = (fs::path(given).parent_path() / "record.xmf").string();
          res.steps = done.step_count();
          res.state_hash = done.state_hash();
          return res;
        }
      }
    }
    rec.emplace(RecordWriter::resume(opt.resume));
    res.record_path = rec->path();
    res.xmf_path = (fs::path(res.record_path).parent_path() / "record.xmf").string();
    world.emplace(rec->checkpoint_world(resolve_threads(sc, opt.threads)));
    plan.threads = world->def().threads;
    log("resuming " + res.record_path + " at step " + std::to_string(world->step_count()));
  } else if (!opt.from_record.empty()) {
    const fs::path dir = new_folder();
    const std::string src = check_restart_source(sc, opt, dir);
    open_folder(dir);
    {
      const RecordReader reader(src);
      plan = plan_of_record(reader);
      recorded_every_steps = recorded_output_every_steps(reader.meta().scenario_text);
    }
    rec.emplace(RecordWriter::restart(src, static_cast<int>(opt.from_frame), res.record_path,
                                      opt.overwrite));
    world.emplace(rec->checkpoint_world(resolve_threads(sc, opt.threads)));
    plan.threads = world->def().threads;
    log("starting from frame " + std::to_string(opt.from_frame) + " of " + src + " (step " +
        std::to_string(world->step_count()) + ")");
  } else {
    open_folder(new_folder());
    if (!opt.overwrite && fs::exists(res.record_path)) {
      throw Error(res.record_path + ": exists; pass --force to replace it");
    }
    if (!opt.overwrite && fs::exists(res.record_path + ".partial")) {
      throw Error(res.record_path +
                  ".partial exists (an interrupted run): resume it with --resume " +
                  res.record_path + " or pass --force to start over");
    }
    world.emplace(initial_world(sc, opt.threads, log));
    plan = plan_run(sc, *world, opt.threads);
    world->set_threads(plan.threads);
    world->set_dt(plan.dt);
    world->reset_clock();
    if (plan.steps_per_collision < 30) {
      log(
          fmt("warning: dt resolves the lightest pair's collision at the impact speed with only "
              "%.1f steps (< 30)",
              plan.steps_per_collision));
    }
    RecordMeta meta;
    meta.scenario_name = sc.name;
    meta.scenario_text = sc.text;
    meta.scenario_path = sc.path;
    meta.seed = sc.seed;
    meta.units = plan.units;
    meta.extra["total_steps"] = std::to_string(plan.total_steps);
    meta.extra["dt_source"] = plan.dt_source;
    meta.extra["aggregate"] = plan.aggregate;
    // The scenario is its text with these applied (rubble/overrides.hpp).
    if (!sc.overrides.empty()) {
      std::string o;
      for (const std::string& s : sc.overrides) o += (o.empty() ? "" : "\n") + s;
      meta.extra["overrides"] = o;
    }
    if (plan.has_impact) {
      const ImpactPlan& ip = plan.impact;
      const StateView s = world->state();
      const auto t = static_cast<std::size_t>(ip.target);
      world->set_velocity(ip.target, s.vx[t] + ip.speed * ip.direction[0],
                          s.vy[t] + ip.speed * ip.direction[1]);
      set_impact(meta, ImpactRecord{ip.target,
                                    {ip.direction[0], ip.direction[1]},
                                    ip.speed,
                                    ip.u_impact,
                                    0,
                                    ip.description});
      log("impact: " + ip.description);
    }
    rec.emplace(res.record_path, meta, *world, fields, opt.overwrite);
  }
  res.plan = plan;

  std::vector<double> stress;
  std::vector<std::int32_t> coordination;
  std::vector<std::int64_t> checkpoint_frames = sc.output.checkpoint_frames;
  std::sort(checkpoint_frames.begin(), checkpoint_frames.end());
  auto append = [&] {
    if (fields.stress || fields.coordination) frame_stress(*world, stress, coordination);
    rec->append_frame(*world, fields.stress ? &stress : nullptr,
                      fields.coordination ? &coordination : nullptr);
    if (std::binary_search(checkpoint_frames.begin(), checkpoint_frames.end(),
                           rec->frames_written() - 1)) {
      rec->write_frame_checkpoint(*world);
    }
    if (opt.on_frame) opt.on_frame(plan, *world, frame_of(*world, fields, &stress, &coordination));
  };
  World& w = *world;
  const std::int64_t every = sc.output.every_steps;
  // Frames fall on multiples of the cadence; a resumed run with another
  // every_steps counts from the step it resumed at, so the spacing stays
  // uniform after it (docs/hdf5-schema.md, *Resuming*).
  std::int64_t phase = 0;
  const bool continued = !opt.resume.empty() || !opt.from_record.empty();
  if (continued && recorded_every_steps != every) phase = world->step_count() % every;
  const std::int64_t ckpt = sc.output.checkpoint_every_steps;
  std::int64_t end = plan.total_steps;
  if (opt.max_steps >= 0) end = std::min(end, w.step_count() + opt.max_steps);
  // (Not again on a resume from the checkpoint taken right after frame 0:
  // the record already holds it.)
  if (rec->frames_written() == 0) {
    // Frame 0: the state right after the impulse (positions and contact
    // forces are the pre-impact ones).
    append();
    if (ckpt > 0) rec->write_checkpoint(w);
  }
  // Steps in runs up to the next output, checkpoint or progress report
  // (step(n) makes one pass over the particles per step instead of two).
  constexpr std::int64_t kProgressSteps = 100;
  while (w.step_count() < end) {
    const std::int64_t k0 = w.step_count();
    std::int64_t next =
        std::min({end, ((k0 - phase) / every + 1) * every + phase, k0 + kProgressSteps});
    if (ckpt > 0) next = std::min(next, (k0 / ckpt + 1) * ckpt);
    w.step(static_cast<int>(next - k0));
    const std::int64_t k = w.step_count();
    check_finite(w);
    if ((k - phase) % every == 0 || k == plan.total_steps) append();
    if (ckpt > 0 && k % ckpt == 0) rec->write_checkpoint(w);
    if (opt.progress) opt.progress(k, plan.total_steps, w.time());
  }
  rec->write_checkpoint(w);
  res.steps = w.step_count();
  res.state_hash = w.state_hash();
  if (w.step_count() >= plan.total_steps) {
    rec->close();
    write_xdmf(res.record_path, res.xmf_path);
  } else {
    // Stopped early on request: leave the .partial record to be resumed.
    res.record_path += ".partial";
  }
  res.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

RecordAnalysisOptions analysis_options_of(const Scenario& scenario) {
  RecordAnalysisOptions o;
  o.alpha = scenario.analysis.alpha;
  o.chain_fraction = scenario.analysis.chain_fraction;
  o.s1 = scenario.analysis.eta_s1;
  o.s2 = scenario.analysis.eta_s2;
  o.window_t0 = scenario.analysis.window_t0;
  return o;
}

}  // namespace rubble
