// sweep_task.cpp — one task of a sweep, run in this process: form an
// aggregate, or run a case and analyse its record; either way a result file
// (TOML) written last, by rename, so that its presence means "finished".
#include <toml++/toml.h>

#include <array>
#include <chrono>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <thread>

#include <unistd.h>

#include "rubble/aggregate.hpp"
#include "rubble/analysis.hpp"
#include "rubble/error.hpp"
#include "rubble/overrides.hpp"
#include "rubble/record.hpp"
#include "rubble/record_analysis.hpp"
#include "rubble/runner.hpp"
#include "sweep.hpp"

namespace rubble::cli::sweep {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string hex(std::uint64_t h) {
  char b[20];
  std::snprintf(b, sizeof b, "%016" PRIx64, h);
  return b;
}

// A TOML basic string.
std::string toml_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (c == '\n') {
      out += "\\n";
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", c);
      out += b;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string number(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  std::string s = b;
  if (s.find_first_of(".en") == std::string::npos) s += ".0";
  return s;
}

void write_result(const std::string& path, const TaskResult& r) {
  std::ostringstream o;
  o << "status = " << (r.ok ? "\"ok\"" : "\"failed\"") << "\n";
  o << "error = " << toml_string(r.error) << "\n";
  o << "state_hash = \"" << r.state_hash << "\"\n";
  o << "steps = " << r.steps << "\n";
  o << "wall_seconds = " << number(r.wall_seconds) << "\n";
  o << "run_seconds = " << number(r.run_seconds) << "\n";
  o << "analysis_seconds = " << number(r.analysis_seconds) << "\n";
  o << "worker = " << toml_string(r.worker) << "\n";
  o << "\n[metrics]\n";
  for (const auto& [k, v] : r.metrics) o << k << " = " << number(v) << "\n";
  const std::string tmp = path + ".partial";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    f << o.str();
    f.flush();
    if (!f) throw Error(tmp + ": cannot write");
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw Error(path + ": cannot rename into place: " + ec.message());
}

// The case's record analysed (rubble/record_analysis.hpp) with the
// scenario's [analysis] settings, its files written into out_dir. The
// metrics are the numbers of its summary.json at that file's precision
// (%.10g; null: NaN), so that a sweep's tables hold what the files hold.
std::map<std::string, double> analyze(const Scenario& sc, const std::string& record,
                                      const std::string& out_dir) {
  const RecordAnalysis a = analyze_record(record, analysis_options_of(sc));
  write_analysis(a, out_dir);
  std::map<std::string, double> out;
  for (const SummaryField& f : summary_fields(a.summary)) {
    if (f.text) continue;
    double v = std::numeric_limits<double>::quiet_NaN();
    if (std::isfinite(f.number)) {
      char b[40];
      std::snprintf(b, sizeof b, "%.10g", f.number);
      v = std::strtod(b, nullptr);
    }
    out[f.key] = v;
  }
  return out;
}

std::string aggregate_of(const std::string& dir, const std::string& formation) {
  return fs::absolute(fs::path(dir) / "aggregates" / (formation + ".h5"))
      .lexically_normal()
      .string();
}

TaskResult form(const Sweep& sw, const std::string& dir, const SweepFormation& f, int threads) {
  TaskResult r;
  const Scenario sc = parse_scenario(sw.scenario_text, sw.scenario, f.overrides);
  FormationReport report;
  World w = form_aggregate(sc, threads, report);
  w.reset_clock();
  // An aggregate file as `rubble form` writes it.
  RecordMeta meta;
  meta.scenario_name = sc.name;
  meta.scenario_text = sc.text;
  meta.scenario_path = sc.path;
  meta.seed = sc.seed;
  meta.extra["formation_static"] = report.reached_static ? "1" : "0";
  meta.extra["formation_steps"] = std::to_string(report.steps);
  std::string o;
  for (const auto& x : sc.overrides) o += (o.empty() ? "" : "\n") + x;
  meta.extra["overrides"] = o;
  write_aggregate(w, meta, aggregate_of(dir, f.id), true);
  r.ok = true;
  r.state_hash = hex(w.state_hash());
  r.steps = report.steps;
  r.run_seconds = report.wall_seconds;
  r.metrics["formation_static"] = report.reached_static ? 1 : 0;
  r.metrics["formation_final_ke_ratio"] = report.final_ke_ratio;
  return r;
}

TaskResult run_case(const Sweep& sw, const std::string& dir, const SweepCase& c, int threads) {
  TaskResult r;
  std::vector<std::string> overrides = c.overrides;
  if (!c.formation.empty()) {
    const std::string agg = aggregate_of(dir, c.formation);
    if (!fs::exists(agg))
      throw Error("aggregate " + agg + " of formation " + c.formation + " missing");
    // The case runs on the aggregate its formation task wrote.
    overrides.push_back("particles={aggregate = " + toml_string(agg) + "}");
  }
  const Scenario sc = parse_scenario(sw.scenario_text, sw.scenario, overrides);
  const fs::path case_dir = fs::path(dir) / "cases" / c.id;
  RunOptions ro;
  ro.out_dir = case_dir.string();
  ro.overwrite = true;  // a record left by a killed sweep is redone
  ro.threads = threads;
  ro.log = [](const std::string& m) { std::fprintf(stderr, "%s\n", m.c_str()); };
  const auto t0 = Clock::now();
  const RunResult rr = run_scenario(sc, ro);
  r.run_seconds = seconds_since(t0);
  r.state_hash = hex(rr.state_hash);
  r.steps = rr.steps;
  const auto t1 = Clock::now();
  r.metrics = analyze(sc, rr.record_path, (case_dir / "analysis").string());
  r.analysis_seconds = seconds_since(t1);
  r.ok = true;
  return r;
}

}  // namespace

int task_count(const Sweep& sw) {
  return static_cast<int>(sw.formations.size() + sw.cases.size());
}

bool is_formation(const Sweep& sw, int task) {
  return task < static_cast<int>(sw.formations.size());
}

std::string task_name(const Sweep& sw, int task) {
  if (is_formation(sw, task))
    return "formation " + sw.formations[static_cast<std::size_t>(task)].id;
  const SweepCase& c = sw.cases[static_cast<std::size_t>(task) - sw.formations.size()];
  return "case " + std::to_string(c.index) + " " + c.id;
}

std::string result_path(const Sweep& sw, const std::string& dir, int task) {
  if (is_formation(sw, task)) {
    return (fs::path(dir) / "aggregates" /
            (sw.formations[static_cast<std::size_t>(task)].id + ".toml"))
        .string();
  }
  const SweepCase& c = sw.cases[static_cast<std::size_t>(task) - sw.formations.size()];
  return (fs::path(dir) / "cases" / c.id / "result.toml").string();
}

std::string record_path(const Sweep& sw, const std::string& dir, int task) {
  if (is_formation(sw, task))
    return aggregate_of(dir, sw.formations[static_cast<std::size_t>(task)].id);
  const SweepCase& c = sw.cases[static_cast<std::size_t>(task) - sw.formations.size()];
  return (fs::path(dir) / "cases" / c.id / "record.h5").string();
}

std::string read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {};
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TaskResult parse_result(const std::string& text) {
  TaskResult r;
  if (text.empty()) {
    r.error = "no result";
    return r;
  }
  try {
    const toml::table t = toml::parse(text);
    r.ok = t["status"].value_or(std::string()) == "ok";
    r.error = t["error"].value_or(std::string());
    r.state_hash = t["state_hash"].value_or(std::string());
    r.steps = t["steps"].value_or(std::int64_t{0});
    r.wall_seconds = t["wall_seconds"].value_or(0.0);
    r.run_seconds = t["run_seconds"].value_or(0.0);
    r.analysis_seconds = t["analysis_seconds"].value_or(0.0);
    r.worker = t["worker"].value_or(std::string());
    if (const toml::table* m = t["metrics"].as_table()) {
      for (const auto& [k, v] : *m) r.metrics[std::string(k.str())] = v.value_or(0.0);
    }
  } catch (const toml::parse_error& e) {
    r = TaskResult{};
    r.error = std::string("unreadable result: ") + std::string(e.description());
  }
  return r;
}

bool verified(const Sweep& sw, const std::string& dir, int task, TaskResult& out) {
  out = parse_result(read_text_file(result_path(sw, dir, task)));
  if (!out.ok) return false;
  try {
    const World w = load_checkpoint(record_path(sw, dir, task), 1);
    return hex(w.state_hash()) == out.state_hash;
  } catch (const Error&) {
    return false;
  }
}

int run_task(const Sweep& sw, const std::string& dir, int task, int threads) {
  const auto t0 = Clock::now();
  const std::string path = result_path(sw, dir, task);
  std::error_code ec;
  fs::create_directories(fs::path(path).parent_path(), ec);
  fs::remove(path, ec);
  TaskResult r;
  try {
    if (is_formation(sw, task)) {
      r = form(sw, dir, sw.formations[static_cast<std::size_t>(task)], threads);
    } else {
      r = run_case(sw, dir, sw.cases[static_cast<std::size_t>(task) - sw.formations.size()],
                   threads);
    }
  } catch (const std::exception& e) {
    // A failing case is a result like any other: the sweep goes on.
    r = TaskResult{};
    r.error = e.what();
    std::fprintf(stderr, "rubble: error: %s\n", e.what());
  }
  r.wall_seconds = seconds_since(t0);
  const char* rank = std::getenv("OMPI_COMM_WORLD_RANK");
  r.worker = "rank " + std::string(rank ? rank : "0") + ", pid " + std::to_string(getpid());
  try {
    write_result(path, r);
  } catch (const Error& e) {
    std::fprintf(stderr, "rubble: error: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace rubble::cli::sweep
