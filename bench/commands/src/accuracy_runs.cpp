// accuracy_runs.cpp — the settings of `rubble bench accuracy` (each a
// scenario text with the knob's keys) and their runs: an impact sampled at
// kFrames equal times, or a formation, timed.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "accuracy_bench.hpp"
#include "measure.hpp"
#include "rubble/aggregate.hpp"
#include "rubble/analysis.hpp"
#include "rubble/runner.hpp"
#include "rubble/scenario.hpp"
#include "rubble/world_analysis.hpp"

namespace rubble::bench::accuracy {

namespace {

using Clock = std::chrono::steady_clock;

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

}  // namespace

std::string today() {
  const std::time_t t = std::time(nullptr);
  char b[32];
  std::strftime(b, sizeof b, "%Y-%m-%d", std::localtime(&t));
  return b;
}

std::string num(double v, const char* f) {
  if (!std::isfinite(v)) return "NaN";
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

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

std::vector<Setting> formation_settings(bool quick) {
  std::vector<Setting> s;
  s.push_back(formation("reference", "soft 1e-4, spc 60", 1e-4, 60));
  s.push_back(formation("soft_modulus_factor", "1e-5 (default)", 1e-5, 30));
  if (!quick) s.push_back(formation("soft_modulus_factor", "1e-4", 1e-4, 30));
  s.push_back(formation("steps_per_collision", "15", 1e-5, 15));
  if (!quick) s.push_back(formation("steps_per_collision", "60", 1e-5, 60));
  return s;
}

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
      const double p0 = process_cpu_seconds();
      w.step(static_cast<int>(snap.steps));
      cpu += process_cpu_seconds() - p0;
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
  const double p0 = process_cpu_seconds();
  World w = form_aggregate(sc, o.threads, rep);
  row.cpu = process_cpu_seconds() - p0;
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

}  // namespace rubble::bench::accuracy
