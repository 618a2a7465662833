// accuracy_bench.hpp — the pieces of `rubble bench accuracy` (see
// accuracy_command.cpp): the settings and their runs (accuracy_runs.cpp)
// and the table, JSON, CSV and plot of the rows (accuracy_report.cpp).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "rubble/accuracy.hpp"
#include "rubble/analysis.hpp"

namespace rubble::bench::accuracy {

// The paper's last frame (Fig. 2) and its frame spacing: 50 steps of
// 2.66e-6 t0 = 1.33e-4 t0, i.e. 22 frames up to 2.92e-3.
constexpr double kTauEnd = 2.92e-3;
constexpr int kFrames = 22;

struct Options {
  bool quick = false;
  bool json = false;
  std::string out_dir = "out/bench";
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

// Today's date (YYYY-MM-DD) and a number as text (NaN for non-finite
// values). CPU time and load: measure.hpp.
std::string today();
std::string num(double v, const char* f = "%.6g");

// The settings of each group, the reference first.
std::vector<Setting> impact_settings(bool quick);
std::vector<Setting> formation_settings(bool quick);

struct ImpactRun {
  std::vector<TrajectorySample> samples;
  double energy_in = 0;  // kinetic energy just after the impulse (J)
  double t0 = 0, l0 = 0;
};

// One impact run of a setting on `aggregate`; fills the row's cost fields
// and returns the samples. `pre`: the pre-impact analysis every run shares
// (computed by the first run).
ImpactRun run_impact(const Setting& st, const Options& o, const std::string& aggregate,
                     std::optional<PreImpact>& pre, Row& row);
// One formation of n particles with a setting; fills the row.
void run_formation(const Setting& st, const Options& o, int n, Row& row);

void print_header(bool formation_group);
void print_row(const Row& r);
void print_json(const Row& r);
void write_csv(const std::vector<Row>& rows, const std::string& path);
void write_plot(const std::vector<Row>& rows, const std::string& path, const std::string& title);

}  // namespace rubble::bench::accuracy
