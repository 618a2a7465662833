// bench_accuracy.cpp — `rubble bench accuracy`: what accuracy costs in time.
//
//   rubble bench accuracy            full sweep (N = 3000 aggregate if present)
//   rubble bench accuracy --quick    N = 500 aggregate, fewer settings, ~1 min
//   rubble bench accuracy --json     one JSON object per row
//
// Every approximation the engine offers is a scenario key; each setting is
// a scenario text with those keys, parsed by parse_scenario, so the sweep
// measures exactly what a user would get:
//   [run]     dt_hertz_fraction (dt as a fraction of the Hertz time of the
//             lightest pair at the impact speed), dt_t0 (the paper's step)
//   [effects] gravity_method = "direct" | "tree", theta, gravity_every = k
//   [formation] soft_modulus_factor, steps_per_collision
// The reference is the tightest setting of every knob: direct gravity every
// step at dt = 1/200 of the Hertz time. The scene is the paper's main case, a
// u_impact = 10 impact toward the centre of mass on a surface particle of a
// bi-disperse aggregate, run to tau = 2.92e-3 (the paper's last frame).
//
// Equal simulated times: the runs are sampled at kFrames equally spaced
// times up to tau_end, and each dt is snapped to divide that interval
// (snap_step), so no interpolation is needed; the dt actually used is
// reported as steps per collision.
//
// Cost: the time of the stepping only (sampling, energies and stresses
// excluded), in this process, one setting after the other. With one thread
// (the default) it is the process CPU time, which a loaded machine inflates
// far less than the wall time; with more threads the wall time (both are
// written to the CSV). ms per step alone would hide the dt knob, so the
// speedup is the reference's time over the setting's for the same simulated
// time, and the plot's cost axis is the time per reference step (= ms per
// step at the reference dt). The load average is recorded with every row.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bench_commands.hpp"
#include "rubble/accuracy.hpp"
#include "rubble/aggregate.hpp"
#include "rubble/analysis.hpp"
#include "rubble/error.hpp"
#include "rubble/render/image.hpp"
#include "rubble/render/plot.hpp"
#include "rubble/render/renderer.hpp"
#include "rubble/runner.hpp"
#include "rubble/scenario.hpp"
#include "rubble/world_analysis.hpp"
#include "validate.hpp"

namespace rubble::cli {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// The paper's last frame (Fig. 2) and its frame spacing: 50 steps of
// 2.66e-6 t0 = 1.33e-4 t0, i.e. 22 frames up to 2.92e-3.
constexpr double kTauEnd = 2.92e-3;
constexpr int kFrames = 22;

struct Options {
  bool quick = false;
  bool json = false;
  std::string out_dir = ".";
  std::string aggregate;  // empty: the default for --quick / full
  int threads = 1;
  int repeat = 0;  // timing repetitions (minimum taken); 0: 1 quick, 2 full
  bool formation = true;
  int formation_n = 0;  // 0: 100 quick, 150 full
};

// One setting: scenario keys appended to [run], [effects] or [formation].
struct Setting {
  std::string group;  // "impact" | "formation"
  std::string knob;   // e.g. "theta"
  std::string value;  // e.g. "0.5"
  std::string run_keys, effects_keys, formation_keys;
};

struct Row {
  Setting setting;
  bool ok = true;
  std::string error;  // why the run failed
  double steps_per_collision = 0;
  std::int64_t steps = 0, gravity_evaluations = 0;
  double wall = 0, cpu = 0;  // s, stepping only (wall clock, process CPU time)
  double time = 0;           // s, the cost basis: cpu with one thread, else wall
  double ms_per_step = 0, speedup = 0, cost = 0;
  AccuracyErrors err{};
  double D_final = 0, eta_final = 0;
  // Formation.
  double filling = 0, coordination = 0, filling_dev = 0, coordination_dev = 0;
  double load = 0;  // 1-minute load average when the row finished
  bool pareto = false;
};

double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double load_average() {
  std::ifstream f("/proc/loadavg");
  double l = 0;
  f >> l;
  return l;
}

std::string today() {
  const std::time_t t = std::time(nullptr);
  char b[32];
  std::strftime(b, sizeof b, "%Y-%m-%d", std::localtime(&t));
  return b;
}

std::string num(double v, const char* f = "%.6g") {
  if (!std::isfinite(v)) return "NaN";
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

Setting impact(std::string knob, std::string value, double hertz_fraction, const char* method,
               double theta, int every, std::string run_override = "") {
  Setting s{"impact", std::move(knob), std::move(value), "", "", ""};
  s.run_keys = run_override.empty() ? "dt_hertz_fraction = " + num(hertz_fraction, "%.17g") + "\n"
                                    : run_override + "\n";
  s.effects_keys = std::string("gravity_method = \"") + method + "\"\n";
  if (std::string(method) == "tree") s.effects_keys += "theta = " + num(theta) + "\n";
  s.effects_keys += "gravity_every = " + std::to_string(every) + "\n";
  return s;
}

constexpr double kRefFraction = 1.0 / 200;

std::vector<Setting> impact_settings(bool quick) {
  std::vector<Setting> s;
  s.push_back(impact("reference", "dt 1/200, direct, k 1", kRefFraction, "direct", 0, 1));
  const std::vector<int> dts =
      quick ? std::vector<int>{100, 50, 20, 10} : std::vector<int>{100, 50, 30, 20, 10};
  for (int d : dts) {
    s.push_back(impact("dt_hertz_fraction", "1/" + std::to_string(d), 1.0 / d, "direct", 0, 1));
  }
  s.push_back(impact("dt_t0", "2.66e-6 (paper)", 0, "direct", 0, 1, "dt_t0 = 2.66e-6"));
  const std::vector<double> thetas =
      quick ? std::vector<double>{0.5, 1.0} : std::vector<double>{0.3, 0.5, 0.7, 1.0};
  for (double th : thetas) s.push_back(impact("theta", num(th), kRefFraction, "tree", th, 1));
  const std::vector<int> ks = quick ? std::vector<int>{5, 50} : std::vector<int>{2, 5, 10, 50};
  for (int k : ks) {
    s.push_back(impact("gravity_every", std::to_string(k), kRefFraction, "direct", 0, k));
  }
  // Tree gravity every 5 steps, all of it on one step or sliced over the
  // five (Effects::gravity_sliced); every-step tree gravity is the theta 0.5
  // row above.
  for (bool sliced : {false, true}) {
    Setting g = impact("gravity_sliced", sliced ? "tree 0.5, k 5, sliced" : "tree 0.5, k 5",
                       kRefFraction, "tree", 0.5, 5);
    g.effects_keys += std::string("gravity_sliced = ") + (sliced ? "true" : "false") + "\n";
    s.push_back(g);
  }
  s.push_back(impact("combined", "dt 1/50, theta 0.5, k 5", 1.0 / 50, "tree", 0.5, 5));
  {
    Setting g = impact("combined", "dt 1/50, theta 0.5, k 5, sliced", 1.0 / 50, "tree", 0.5, 5);
    g.effects_keys += "gravity_sliced = true\n";
    s.push_back(g);
  }
  if (!quick) {
    s.push_back(impact("combined", "dt 1/30, theta 0.5, k 10", 1.0 / 30, "tree", 0.5, 10));
    s.push_back(impact("combined", "dt 1/20, theta 0.7, k 10", 1.0 / 20, "tree", 0.7, 10));
    s.push_back(impact("combined", "dt 1/100, theta 0.5, k 5", 1.0 / 100, "tree", 0.5, 5));
  }
  // The scenario defaults (rubble/scenario.hpp), whatever they are: no
  // [run] dt key and no [effects] keys.
  Setting d{"impact", "defaults", "scenario defaults", "", "", ""};
  s.push_back(d);
  return s;
}

Setting formation(std::string knob, std::string value, double soft, double spc) {
  Setting s{"formation", std::move(knob), std::move(value), "", "", ""};
  s.formation_keys =
      "soft_modulus_factor = " + num(soft) + "\nsteps_per_collision = " + num(spc) + "\n";
  return s;
}

// Formation is the slow part (hundreds of thousands of steps even for a
// small N; the collapse dominates), so it runs on a small N and the
// reference is only ~6x the default's work (the Hertz time grows as
// E^(-2/5): soft 1e-4 needs 2.5x the steps of 1e-5, 60 steps per collision
// 2x those of 30). A formation is chaotic: the deviations are differences
// between two packings of the same particles, not a convergence series.
std::vector<Setting> formation_settings(bool quick) {
  std::vector<Setting> s;
  s.push_back(formation("reference", "soft 1e-4, spc 60", 1e-4, 60));
  s.push_back(formation("soft_modulus_factor", "1e-5 (default)", 1e-5, 30));
  if (!quick) s.push_back(formation("soft_modulus_factor", "1e-4", 1e-4, 30));
  s.push_back(formation("steps_per_collision", "15", 1e-5, 15));
  if (!quick) s.push_back(formation("steps_per_collision", "60", 1e-5, 60));
  return s;
}

std::string impact_text(const Setting& s, const std::string& aggregate, int threads) {
  return "[scenario]\nname = \"accuracy\"\n"
         "[particles]\naggregate = \"" +
         aggregate +
         "\"\n"
         "[impact]\ntarget = \"surface\"\npolar_angle_deg = 90\ndirection = \"center\"\n"
         "u_impact = 10\n"
         "[run]\nduration_t0 = " +
         num(kTauEnd, "%.17g") + "\nthreads = " + std::to_string(threads) + "\n" + s.run_keys +
         "[effects]\n" + s.effects_keys;
}

std::string formation_text(const Setting& s, int n, int threads) {
  return "[scenario]\nname = \"accuracy_formation\"\nseed = 150\n"
         "[particles]\ndistribution = \"bidisperse\"\ncount = " +
         std::to_string(n) +
         "\ndiameters = [5.0, 10.0]\n"
         "[formation]\n" +
         s.formation_keys + "[run]\nduration_t0 = 1\nthreads = " + std::to_string(threads) + "\n";
}

struct ImpactRun {
  std::vector<TrajectorySample> samples;
  double energy_in = 0;  // kinetic energy just after the impulse (J)
  double t0 = 0, l0 = 0;
};

// One impact run of a setting; fills the row's cost fields and returns the
// samples. Timing repetitions re-run the whole setting from the aggregate
// (deterministic: the samples are the same bits each time).
ImpactRun run_impact(const Setting& st, const Options& o, const std::string& aggregate,
                     std::optional<PreImpact>& pre, Row& row) {
  const std::string text = impact_text(st, aggregate, o.threads);
  const Scenario sc = parse_scenario(text, "bench-accuracy.toml");
  const int reps = o.repeat > 0 ? o.repeat : (o.quick ? 1 : 2);
  ImpactRun out;
  row.wall = row.cpu = row.time = 1e300;
  for (int rep = 0; rep < reps; ++rep) {
    World w = initial_world(sc, o.threads);
    const RunPlan plan = plan_run(sc, w, o.threads);
    // The pre-impact analysis every run shares: force chains (S1) need Tr(sigma0).
    if (!pre) pre = pre_impact(structure_input(w, plan.units), {});
    const double t_end = kTauEnd * plan.units.t0;
    const double interval = t_end / kFrames;
    const SnappedStep snap = snap_step(plan.dt, interval);
    w.set_dt(snap.dt);
    w.reset_clock();
    // The impulse, as run_scenario applies it.
    const ImpactPlan& ip = plan.impact;
    {
      const StateView s = w.state();
      const auto t = static_cast<std::size_t>(ip.target);
      w.set_velocity(ip.target, s.vx[t] + ip.speed * ip.direction[0],
                     s.vy[t] + ip.speed * ip.direction[1]);
    }
    w.reset_counters();
    const double t_c = plan.steps_per_collision * plan.dt;
    row.steps_per_collision = t_c / snap.dt;
    const bool record = rep == 0;
    std::optional<PropagationAnalyzer> analyzer;
    if (record) {
      out.energy_in = w.kinetic_energy();
      out.t0 = plan.units.t0;
      out.l0 = plan.units.l0;
      const PropagationSetup setup =
          propagation_setup(*pre, snap.dt, ip.target, ip.direction, ip.u_impact, 0);
      analyzer.emplace(setup, PropagationOptions{});
      out.samples.reserve(kFrames);
    }
    const double sigma_scale = nondimensional_stress_scale(plan.units);
    std::vector<double> stress;
    std::vector<std::int32_t> coordination;
    double wall = 0, cpu = 0;
    for (int f = 1; f <= kFrames; ++f) {
      const auto c0 = Clock::now();
      const double p0 = cpu_seconds();
      w.step(static_cast<int>(snap.steps));
      cpu += cpu_seconds() - p0;
      wall += std::chrono::duration<double>(Clock::now() - c0).count();
      if (!record) continue;
      // The exact output time (the clock sums dt and drifts by rounding).
      const double time = interval * f;
      const StateView s = w.state();
      frame_stress(w, stress, coordination);
      for (double& v : stress) v *= sigma_scale;
      PropagationFrame fr;
      fr.step = w.step_count();
      fr.time = w.time();
      fr.x = s.x;
      fr.y = s.y;
      fr.vx = s.vx;
      fr.vy = s.vy;
      fr.contacts = w.contacts();
      fr.has_contacts = true;
      fr.stress = stress;
      const FrameMetrics& m = analyzer->add_frame(fr);
      TrajectorySample smp;
      smp.time = time;
      smp.x.assign(s.x.begin(), s.x.end());
      smp.y.assign(s.y.begin(), s.y.end());
      smp.vx.assign(s.vx.begin(), s.vx.end());
      smp.vy.assign(s.vy.begin(), s.vy.end());
      smp.energy = w.energies().total();
      smp.D = m.D;
      smp.eta = m.eta;
      out.samples.push_back(std::move(smp));
    }
    row.wall = std::min(row.wall, wall);
    row.cpu = std::min(row.cpu, cpu);
    row.time = std::min(row.time, o.threads == 1 ? cpu : wall);
    row.steps = w.step_count();
    row.gravity_evaluations = w.counters().gravity_evaluations;
  }
  row.ms_per_step = 1e3 * row.time / static_cast<double>(row.steps);
  row.D_final = out.samples.back().D;
  row.eta_final = out.samples.back().eta;
  return out;
}

void run_formation(const Setting& st, const Options& o, int n, Row& row) {
  const Scenario sc =
      parse_scenario(formation_text(st, n, o.threads), "bench-accuracy-formation.toml");
  FormationReport rep;
  const auto c0 = Clock::now();
  const double p0 = cpu_seconds();
  World w = form_aggregate(sc, o.threads, rep);
  row.cpu = cpu_seconds() - p0;
  row.wall = std::chrono::duration<double>(Clock::now() - c0).count();
  row.time = o.threads == 1 ? row.cpu : row.wall;
  row.steps = rep.steps;
  row.ms_per_step = 1e3 * row.time / static_cast<double>(rep.steps);
  const StateView s = w.state();
  const Units units = compute_units(s.x, s.y, s.radius, s.mass, w.def().gravitational_constant);
  const StructureReport r = analyze_structure(structure_input(w, units), {});
  row.filling = r.filling_fraction;
  row.coordination = r.coordination_no_rattlers;
}

void print_header(bool formation_group) {
  if (!formation_group) {
    std::printf("%-18s %-30s %7s %7s %6s %8s %8s %10s %10s %10s %10s %10s %5s\n", "knob", "value",
                "steps/tc", "steps", "grav", "ms/step", "speedup", "pos_rms[d]", "vel_rel",
                "D_maxdev", "eta_dev", "energy_rel", "load");
  } else {
    std::printf("%-20s %-18s %9s %9s %8s %8s %8s %8s %8s %5s\n", "knob", "value", "steps", "time_s",
                "ms/step", "speedup", "filling", "Z", "dZ", "load");
  }
}

void print_row(const Row& r) {
  const Setting& s = r.setting;
  if (!r.ok) {
    std::printf("%-18s %-30s failed: %s\n", s.knob.c_str(), s.value.c_str(), r.error.c_str());
  } else if (s.group == "impact") {
    std::printf(
        "%-18s %-30s %7.1f %7lld %6lld %8.4f %8.2f %10.3g %10.3g %10.3g %10.3g %10.3g %5.1f\n",
        s.knob.c_str(), s.value.c_str(), r.steps_per_collision, static_cast<long long>(r.steps),
        static_cast<long long>(r.gravity_evaluations), r.ms_per_step, r.speedup, r.err.pos_rms_err,
        r.err.vel_rel_err, r.err.D_max_dev, r.err.eta_dev, r.err.energy_rel_err, r.load);
  } else {
    std::printf("%-20s %-18s %9lld %9.2f %8.4f %8.2f %8.4f %8.3f %8.3f %5.1f\n", s.knob.c_str(),
                s.value.c_str(), static_cast<long long>(r.steps), r.time, r.ms_per_step, r.speedup,
                r.filling, r.coordination, r.coordination_dev, r.load);
  }
  std::fflush(stdout);
}

std::string json_escape(const std::string& v) {
  std::string o;
  for (char c : v) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o;
}

std::string jnum(double v) {
  return std::isfinite(v) ? num(v, "%.6g") : "null";
}

void print_json(const Row& r) {
  const Setting& s = r.setting;
  std::string j = "{\"group\": \"" + s.group + "\", \"knob\": \"" + json_escape(s.knob) +
                  "\", \"value\": \"" + json_escape(s.value) +
                  "\", \"ok\": " + (r.ok ? "true" : "false");
  if (!r.ok) j += ", \"error\": \"" + json_escape(r.error) + "\"";
  j += ", \"ms_per_step\": " + jnum(r.ms_per_step) + ", \"speedup\": " + jnum(r.speedup) +
       ", \"time_s\": " + jnum(r.time) + ", \"wall_s\": " + jnum(r.wall) +
       ", \"cpu_s\": " + jnum(r.cpu) + ", \"steps\": " + std::to_string(r.steps);
  if (s.group == "impact") {
    j += ", \"steps_per_collision\": " + jnum(r.steps_per_collision) +
         ", \"gravity_evaluations\": " + std::to_string(r.gravity_evaluations) +
         ", \"pos_rms_err\": " + jnum(r.err.pos_rms_err) +
         ", \"pos_rms_err_max\": " + jnum(r.err.pos_rms_err_max) +
         ", \"vel_rel_err\": " + jnum(r.err.vel_rel_err) +
         ", \"D_max_dev\": " + jnum(r.err.D_max_dev) + ", \"eta_dev\": " + jnum(r.err.eta_dev) +
         ", \"energy_rel_err\": " + jnum(r.err.energy_rel_err) +
         ", \"pareto\": " + (r.pareto ? "true" : "false");
  } else {
    j += ", \"pos_rms_err\": null, \"filling\": " + jnum(r.filling) +
         ", \"coordination\": " + jnum(r.coordination) +
         ", \"filling_dev\": " + jnum(r.filling_dev) +
         ", \"coordination_dev\": " + jnum(r.coordination_dev);
  }
  j += ", \"load\": " + jnum(r.load) + "}";
  std::printf("%s\n", j.c_str());
  std::fflush(stdout);
}

void write_csv(const std::vector<Row>& rows, const std::string& path) {
  std::ofstream f(path);
  if (!f) throw Error(path + ": cannot write");
  f << "group,knob,value,ok,steps_per_collision,steps,gravity_evaluations,time_s,wall_s,cpu_s,ms_"
       "per_step,"
       "speedup,cost_ms_per_ref_step,pos_rms_err,pos_rms_err_max,vel_rel_err,D_max_dev,"
       "eta_dev,energy_rel_err,D_final,eta_final,filling,coordination,filling_dev,"
       "coordination_dev,pareto,load1\n";
  for (const Row& r : rows) {
    const Setting& s = r.setting;
    const bool imp = s.group == "impact";
    auto opt = [&](bool on, double v) { return on ? num(v) : std::string(); };
    f << s.group << ',' << s.knob << ",\"" << s.value << "\"," << (r.ok ? 1 : 0) << ','
      << opt(imp, r.steps_per_collision) << ',' << r.steps << ','
      << (imp ? std::to_string(r.gravity_evaluations) : "") << ',' << num(r.time) << ','
      << num(r.wall) << ',' << num(r.cpu) << ',' << num(r.ms_per_step) << ',' << num(r.speedup)
      << ',' << opt(imp, r.cost) << ',' << opt(imp, r.err.pos_rms_err) << ','
      << opt(imp, r.err.pos_rms_err_max) << ',' << opt(imp, r.err.vel_rel_err) << ','
      << opt(imp, r.err.D_max_dev) << ',' << opt(imp, r.err.eta_dev) << ','
      << opt(imp, r.err.energy_rel_err) << ',' << opt(imp, r.D_final) << ','
      << opt(imp, r.eta_final) << ',' << opt(!imp, r.filling) << ',' << opt(!imp, r.coordination)
      << ',' << opt(!imp, r.filling_dev) << ',' << opt(!imp, r.coordination_dev) << ','
      << (imp ? (r.pareto ? "1" : "0") : "") << ',' << num(r.load, "%.2f") << '\n';
  }
  if (!f) throw Error(path + ": write failed");
}

// Error against cost, log-log, one colour per knob, the Pareto front as a
// dashed line through its points. The reference (error 0) cannot be drawn
// on a log axis; it is the right-most cost and named in the title.
void write_plot(const std::vector<Row>& rows, const std::string& path, const std::string& title) {
  render::PlotSpec spec;
  spec.title = title;
  spec.x = {"time per reference step (ms)", true, {}, {}};
  spec.y = {"RMS position error at tau = 2.92e-3 (mean diameters)", true, {}, {}};
  spec.width = 1200;
  spec.height = 800;
  // Bottom left is cheap and accurate at once: the corner no setting reaches
  // (at the top right the legend hid the dt 1/100 point).
  spec.legend_corner = render::PlotSpec::Corner::BottomLeft;
  std::vector<std::string> knobs;
  for (const Row& r : rows) {
    if (r.setting.group != "impact" || !r.ok || r.setting.knob == "reference") continue;
    if (std::find(knobs.begin(), knobs.end(), r.setting.knob) == knobs.end()) {
      knobs.push_back(r.setting.knob);
    }
  }
  // A floor for exact zeros (e.g. a setting identical to the reference).
  constexpr double kFloor = 1e-16;
  std::vector<std::pair<double, double>> front;
  for (std::size_t k = 0; k < knobs.size(); ++k) {
    render::Series s;
    s.label = knobs[k];
    s.style = render::SeriesStyle::Points;
    s.color = render::series_color(static_cast<int>(k));
    s.width = 9;
    for (const Row& r : rows) {
      if (r.setting.group != "impact" || !r.ok || r.setting.knob != knobs[k]) continue;
      s.x.push_back(r.cost);
      s.y.push_back(std::max(r.err.pos_rms_err, kFloor));
    }
    spec.series.push_back(std::move(s));
  }
  for (const Row& r : rows) {
    if (r.pareto && r.setting.knob != "reference") {
      front.emplace_back(r.cost, std::max(r.err.pos_rms_err, kFloor));
    }
  }
  std::sort(front.begin(), front.end());
  if (!front.empty()) {
    render::Series pf;
    pf.label = "Pareto front";
    pf.style = render::SeriesStyle::Line;
    pf.color = {0, 0, 0, 1};
    pf.dashed = true;
    for (const auto& [c, e] : front) {
      pf.x.push_back(c);
      pf.y.push_back(e);
    }
    spec.series.push_back(std::move(pf));
  }
  render::Renderer renderer(spec.width, spec.height);
  render::write_png(renderer.render(render::build_plot(spec)), path);
}

void run(const Options& o) {
  if (o.threads < 1) throw Error("rubble bench accuracy: --threads must be >= 1");
  if (o.formation_n != 0 && o.formation_n < 8)
    throw Error("rubble bench accuracy: --formation-n must be >= 8");
  std::string aggregate = o.aggregate;
  std::string note;
  if (aggregate.empty()) {
    const std::string small = "scenarios/aggregates/bidisperse_500.h5";
    const std::string large = "scenarios/aggregates/bidisperse_3000.h5";
    aggregate = small;
    if (!o.quick) {
      if (fs::exists(large)) {
        aggregate = large;
      } else {
        note = "note: " + large + " not found; the full sweep runs on " + small;
      }
    }
  }
  if (!fs::exists(aggregate)) {
    throw Error("rubble bench accuracy: " + aggregate +
                ": aggregate not found (run from the repository root or pass --aggregate)");
  }
  aggregate = fs::absolute(aggregate).lexically_normal().string();
  std::error_code ec;
  fs::create_directories(o.out_dir, ec);
  if (ec) throw Error(o.out_dir + ": cannot create output folder: " + ec.message());
  const std::string stem =
      (fs::path(o.out_dir) / ("accuracy-" + today() + (o.quick ? "-quick" : ""))).string();

  if (!o.json) {
    if (!note.empty()) std::printf("%s\n", note.c_str());
    std::printf(
        "aggregate %s, u_impact = 10 surface impact to tau = %.3g, %d samples, "
        "%d thread(s) (times: %s), load average %.2f\n",
        aggregate.c_str(), kTauEnd, kFrames, o.threads,
        o.threads == 1 ? "process CPU time" : "wall clock", load_average());
    std::printf(
        "errors against the reference (dt 1/200 of the Hertz time, direct gravity "
        "every step)\n");
    print_header(false);
  }

  std::vector<Row> rows;
  std::optional<PreImpact> pre;
  ImpactRun ref;
  double ref_wall = 0;
  std::int64_t ref_steps = 0;
  for (const Setting& st : impact_settings(o.quick)) {
    Row row;
    row.setting = st;
    try {
      ImpactRun r = run_impact(st, o, aggregate, pre, row);
      if (st.knob == "reference") {
        ref = std::move(r);
        ref_wall = row.time;
        ref_steps = row.steps;
        row.err = {};
      } else {
        row.err = compare_trajectories(ref.samples, r.samples, ref.l0, ref.energy_in);
      }
      row.speedup = ref_wall / row.time;
      row.cost = 1e3 * row.time / static_cast<double>(ref_steps);
    } catch (const Error& e) {
      if (st.knob == "reference") throw;
      row.ok = false;
      row.error = e.what();
    }
    row.load = load_average();
    rows.push_back(row);
    if (!o.json) print_row(row);
  }

  // Pareto front of the impact settings: cost against position error.
  {
    std::vector<double> cost, err;
    std::vector<std::size_t> idx;
    for (std::size_t k = 0; k < rows.size(); ++k) {
      if (!rows[k].ok) continue;
      idx.push_back(k);
      cost.push_back(rows[k].cost);
      err.push_back(rows[k].err.pos_rms_err);
    }
    const std::vector<std::uint8_t> front = pareto_front(cost, err);
    for (std::size_t k = 0; k < idx.size(); ++k) rows[idx[k]].pareto = front[k] != 0;
    if (!o.json) {
      std::printf("Pareto front (cost vs position error):");
      for (std::size_t k : idx) {
        if (rows[k].pareto) {
          std::printf(" [%s %s]", rows[k].setting.knob.c_str(), rows[k].setting.value.c_str());
        }
      }
      std::printf("\n");
    }
  }

  const int formation_n = o.formation_n > 0 ? o.formation_n : (o.quick ? 100 : 150);
  if (o.formation) {
    if (!o.json) {
      std::printf(
          "\nformation of N = %d (bi-disperse, seed 150): final packing against the "
          "reference (soft_modulus_factor 1e-4, 60 steps per collision)\n",
          formation_n);
      print_header(true);
    }
    double fref_wall = 0, fref_fill = 0, fref_z = 0;
    for (const Setting& st : formation_settings(o.quick)) {
      Row row;
      row.setting = st;
      try {
        run_formation(st, o, formation_n, row);
        if (st.knob == "reference") {
          fref_wall = row.time;
          fref_fill = row.filling;
          fref_z = row.coordination;
        }
        row.speedup = fref_wall / row.time;
        row.filling_dev = row.filling - fref_fill;
        row.coordination_dev = row.coordination - fref_z;
      } catch (const Error& e) {
        if (st.knob == "reference") throw;
        row.ok = false;
        row.error = e.what();
      }
      row.load = load_average();
      rows.push_back(row);
      if (!o.json) print_row(row);
    }
  }

  if (o.json) {
    for (const Row& r : rows) print_json(r);
  }
  write_csv(rows, stem + ".csv");
  const std::string n_text = std::to_string(pre ? pre->x.size() : 0);
  write_plot(rows, stem + ".png",
             "What accuracy costs: N = " + n_text +
                 ", u_impact = 10, reference dt 1/200 t_c, direct, k 1");
  if (!o.json) std::printf("\nwrote %s.csv and %s.png\n", stem.c_str(), stem.c_str());
}

}  // namespace

void add_bench_accuracy(CLI::App& bench) {
  auto opts = std::make_shared<Options>();
  auto* cmd = bench.add_subcommand(
      "accuracy", "Error against a reference and time of every accuracy knob (Pareto front)");
  cmd->add_flag("--quick", opts->quick,
                "Small shipped aggregate (N = 500), fewer settings, formation of N = 100");
  cmd->add_flag("--json", opts->json, "One JSON object per row");
  cmd->add_option("-o,--out", opts->out_dir, "Folder for accuracy-<date>.csv and .png")
      ->capture_default_str();
  cmd->add_option("--aggregate", opts->aggregate,
                  "Aggregate (.h5) to impact (default: scenarios/aggregates/bidisperse_3000.h5, "
                  "or _500 with --quick or when missing)");
  cmd->add_option("--threads", opts->threads, "Worker threads")
      ->check(integer_in(1, kMaxThreads))
      ->capture_default_str();
  cmd->add_option("--repeat", opts->repeat,
                  "Timing repetitions per setting, the minimum is kept (0: 1 quick, 2 full)")
      ->capture_default_str();
  cmd->add_option("--formation-n", opts->formation_n,
                  "Particles of the formation sweep (0: 100 with --quick, else 150)")
      ->capture_default_str();
  cmd->add_flag("!--no-formation", opts->formation, "Skip the formation sweep");
  cmd->callback([opts] { run(*opts); });
}

}  // namespace rubble::cli
