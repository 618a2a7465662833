// rubble/sweep.hpp — ensembles and parameter sweeps: a sweep file (TOML) names
// a base scenario, fixed overrides, axes of values for any scenario keys and
// the metrics to collect; it expands into cases, each a list of overrides of
// the base scenario. Format: scenarios/README.md "Sweep files". The runner
// (`rubble sweep`) lives in cli/.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace rubble {

struct SweepAxis {
  std::string key;                  // dotted scenario key, e.g. "impact.u_impact"
  std::vector<std::string> values;  // canonical TOML text of each value (rubble/overrides.hpp)
  std::vector<double> numbers;      // the values as numbers (when numeric)
  bool numeric = false;             // every value an integer or a float
  // Averaged over in the ensemble statistics (realizations): default true
  // for scenario.seed, false otherwise.
  bool ensemble = false;
};

struct SweepCase {
  int index = 0;        // position in the expansion (first axis outermost)
  std::string id;       // stable id: "c" + 12 hex digits of a hash of axis_overrides
  std::vector<int> at;  // index of this case's value on each axis
  std::vector<std::string> axis_overrides;  // "key=value" of each axis, in axis order
  std::vector<std::string> overrides;       // the sweep's fixed ones, then axis_overrides
  std::string formation;                    // formation id, "" when the base names an aggregate
};

// An aggregate the sweep forms (cases whose [particles] give a distribution):
// one per distinct set of the keys a formation reads ([scenario] seed,
// [particles], [material], [effects], [formation]).
struct SweepFormation {
  std::string id;                      // "f" + 12 hex digits of a hash of those keys
  std::vector<std::string> overrides;  // those of its first case (the others agree on the keys)
  std::vector<int> cases;              // indices of the cases that use it
};

struct Sweep {
  std::string path;  // the sweep file
  std::string text;  // its text
  std::string name;  // [sweep] name, default: file stem
  std::string description;
  std::string scenario;            // base scenario, absolute path
  std::string scenario_text;       // its text
  std::vector<std::string> fixed;  // [set] overrides, canonical "key=value", sorted
  std::vector<SweepAxis> axes;
  std::vector<std::string> metrics;  // `rubble analyze --json` keys
  int threads = 1;                   // threads per case
  std::vector<SweepCase> cases;
  std::vector<SweepFormation> formations;
  // Hash (16 hex digits) of everything that decides the cases' records: the
  // base scenario's path and text and every case's overrides.
  std::string fingerprint;
};

// Reads, expands and validates a sweep: every case's scenario is parsed
// (rubble/scenario.hpp) before anything runs. Throws rubble::Error
// "FILE:LINE: [table] key: reason" for the sweep file's own keys, and for a
// case's scenario error "FILE: case K (key=value, ...): <the scenario's error>".
// validate_cases = false skips the per-case scenario checks (a worker
// process running one task of a sweep its coordinator validated).
Sweep load_sweep(const std::string& path, bool validate_cases = true);
Sweep parse_sweep(const std::string& text, const std::string& path, bool validate_cases = true);

// The numeric keys of `rubble analyze --json` that a sweep may collect
// (summary_number_keys() of rubble/record_analysis.hpp).
const std::vector<std::string>& analyze_metric_keys();

// 64-bit FNV-1a of a text, as 16 hex digits (stable across builds and hosts).
std::string stable_hash(const std::string& text);

// Mean, standard deviation (n - 1) and the 95% confidence interval of the
// mean (Student t with n - 1 degrees of freedom) of the finite values.
struct EnsembleStats {
  int n = 0;
  double mean = 0, sd = 0, ci_lo = 0, ci_hi = 0;  // NaN where undefined (n < 1, sd: n < 2)
};
EnsembleStats ensemble_stats(const std::vector<double>& values);

// The p-quantile of Student's t distribution with df degrees of freedom
// (p in (0, 1), df >= 1), e.g. student_t_quantile(0.975, 4) = 2.7764.
double student_t_quantile(double p, int df);

}  // namespace rubble
