// cases.cpp — the paper's impact runs: scenario text -> run ->
// record -> pre-impact structure and propagation metrics of every frame.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "rubble/console/progress.hpp"
#include "rubble/error.hpp"
#include "rubble/record.hpp"
#include "rubble/record_analysis.hpp"
#include "rubble/reproduce/reproduce.hpp"
#include "text.hpp"

namespace rubble::reproduce {

namespace fs = std::filesystem;

namespace {

// The aggregate path a scenario text names (relative to the scenario), or "".
std::string aggregate_of(const std::string& text) {
  std::istringstream in(text);
  std::string line, table;
  while (std::getline(in, line)) {
    const std::string t = trim(line);
    if (!t.empty() && t[0] == '[') table = t;
    if (table == "[particles]" && line_key(line) == "aggregate") {
      const auto q0 = t.find('"');
      const auto q1 = t.find('"', q0 + 1);
      if (q0 != std::string::npos && q1 != std::string::npos) return t.substr(q0 + 1, q1 - q0 - 1);
    }
  }
  return {};
}

}  // namespace

std::vector<CaseSpec> paper_cases() {
  return {
      {"bidisp_u1", "bidisp_u1.toml", "a, u = 1"},
      {"bidisp_u10", "bidisp_u10.toml", "a, u = 10"},
      {"bidisp_u100", "bidisp_u100.toml", "a, u = 100"},
      {"bidisp_u1000", "bidisp_u1000.toml", "a, u = 1000"},
      {"interior_b", "interior_b.toml", "b"},
      {"interior_c", "interior_c.toml", "c"},
      {"interior_d", "interior_d.toml", "d"},
      {"boulder_u021", "boulder_u021.toml", "boulder, u = 0.21"},
      {"powerlaw_u464", "powerlaw_u464.toml", "power law, u = 4.64"},
  };
}

std::string adapt_scenario_text(const std::string& text, const std::string& aggregate,
                                double duration_scale, int gravity_every) {
  std::istringstream in(text);
  std::ostringstream out;
  std::string line, table;
  bool in_render = false, gravity_done = gravity_every <= 1;
  while (std::getline(in, line)) {
    const std::string t = trim(line);
    if (!t.empty() && t[0] == '[') {
      table = t;
      in_render = t.rfind("[[render]]", 0) == 0;
      if (!gravity_done && t == "[effects]") {
        out << line << "\ngravity_every = " << gravity_every << "\n";
        gravity_done = true;
        continue;
      }
    }
    // reproduce draws its own figures from the records.
    if (in_render) continue;
    const std::string key = line_key(line);
    if (!aggregate.empty() && table == "[particles]" && key == "aggregate") {
      out << "aggregate = \"" << aggregate << "\"\n";
      continue;
    }
    // A mass in mean particle masses names a particle of the scenario's own
    // size distribution; a stand-in aggregate of another one has none.
    if (!aggregate.empty() && table == "[impact]" && key == "mass_over_mean") continue;
    if (gravity_every > 1 && table == "[effects]" && key == "gravity_every") continue;
    if (duration_scale != 1 && table == "[run]" && key == "duration_t0") {
      const double v = std::strtod(line.substr(line.find('=') + 1).c_str(), nullptr);
      char buf[80];
      std::snprintf(buf, sizeof buf, "duration_t0 = %.6g\n", v * duration_scale);
      out << buf;
      continue;
    }
    out << line << "\n";
  }
  if (!gravity_done) out << "\n[effects]\ngravity_every = " << gravity_every << "\n";
  return out.str();
}

int nearest_frame(const CaseResult& c, double tau) {
  int best = 0;
  for (std::size_t k = 1; k < c.metrics.size(); ++k) {
    if (std::fabs(c.metrics[k].tau - tau) <
        std::fabs(c.metrics[static_cast<std::size_t>(best)].tau - tau)) {
      best = static_cast<int>(k);
    }
  }
  return best;
}

CaseResult run_case(const CaseSpec& spec, const CaseOptions& options) {
  CaseResult res;
  res.spec = spec;
  const fs::path scenario = fs::path(options.repo) / "scenarios" / "paper" / spec.scenario;
  res.spec.scenario = scenario.string();
  const std::string text = read_text(scenario.string());

  // Which aggregate: quick runs use the shipped N = 500 one for every case.
  std::string aggregate;
  const std::string named = aggregate_of(text);
  if (options.quick) {
    aggregate =
        (fs::path(options.repo) / "scenarios" / "aggregates" / "bidisperse_500.h5").string();
    if (spec.key.rfind("boulder", 0) == 0) {
      res.skipped = "the quick aggregate (bidisperse_500.h5) has no surface boulders";
      return res;
    }
    if (named.find("bidisperse_3000") == std::string::npos) {
      res.note =
          "stand-in: run on bidisperse_500.h5 instead of " + fs::path(named).filename().string();
    }
  } else if (!options.bidisperse_aggregate.empty()) {
    if (named.find("bidisperse_3000") == std::string::npos) {
      res.skipped = "not a case of the bi-disperse aggregate";
      return res;
    }
    aggregate = options.bidisperse_aggregate;
  } else {
    const fs::path p = fs::weakly_canonical(scenario.parent_path() / named);
    if (!fs::exists(p)) {
      res.skipped = "aggregate " + fs::path(named).filename().string() +
                    " does not exist yet (form it: see scenarios/aggregates/" +
                    fs::path(named).stem().string() + ".toml)";
      return res;
    }
  }
  res.aggregate = aggregate.empty() ? named : aggregate;

  const auto wall0 = std::chrono::steady_clock::now();
  const Scenario sc = parse_scenario(
      adapt_scenario_text(text, aggregate, options.duration_scale, options.gravity_every),
      scenario.string());
  RunOptions ro;
  ro.out_dir = (fs::path(options.work_dir) / spec.key).string();
  ro.overwrite = true;
  ro.threads = options.threads;
  ro.log = [&](const std::string& m) {
    if (options.log) options.log("  " + spec.key + ": " + m);
  };
  std::unique_ptr<console::Progress> progress;
  ro.progress = [&](std::int64_t k, std::int64_t total, double t) {
    if (!progress) progress = std::make_unique<console::Progress>("run " + spec.key, total);
    progress->update(k, t);
  };
  RunResult rr;
  try {
    rr = run_scenario(sc, ro);
  } catch (const Error& e) {
    // A case whose target does not exist on this aggregate (e.g. no boulder)
    // is reported, not fatal: the other figures still come out.
    res.skipped = std::string("run failed: ") + e.what();
    // End the display's line (on a terminal the next lines would run on).
    if (progress) progress->finish("run " + spec.key + ": failed");
    return res;
  }
  if (progress) progress->finish(rr.steps, static_cast<double>(rr.steps) * rr.plan.dt);
  res.plan = rr.plan;
  res.record = rr.record_path;
  res.steps = rr.steps;

  // The record's analysis with the scenario's [analysis] settings: the
  // pre-impact structure from frame 0 (positions and contact forces are the
  // pre-impact ones, see runner.cpp) and the propagation over every frame.
  RecordAnalysis a = analyze_record(rr.record_path, analysis_options_of(sc));
  res.units = a.units;
  res.particles = a.summary.particles;
  res.structure = std::move(a.structure);
  res.metrics = std::move(a.frames);
  res.chain = std::move(a.chain);
  res.radius_of_gyration = a.radius_of_gyration;
  res.u_threshold = a.summary.u_threshold;
  res.impact_particle = a.impact.particle;
  res.impact_mass_over_mean =
      a.statics.mass[static_cast<std::size_t>(a.impact.particle)] / a.units.m_bar;
  res.impact_dir[0] = a.impact.direction[0];
  res.impact_dir[1] = a.impact.direction[1];
  res.impact_x = a.impact_x;
  res.impact_y = a.impact_y;
  res.response_delay = a.summary.response_delay;
  res.response_delay_bins = a.summary.response_delay_bins;
  res.response_delay_chain_first = a.summary.response_delay_chain_first;
  res.distance_ceiling = a.distance_ceiling;
  res.ran = true;
  res.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

}  // namespace rubble::reproduce
