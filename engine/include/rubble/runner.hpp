// rubble/runner.hpp — running a scenario end to end into an HDF5 record:
// the library behind `rubble run` (and `rubble reproduce`).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "rubble/aggregate.hpp"
#include "rubble/record.hpp"
#include "rubble/record_analysis.hpp"
#include "rubble/scenario.hpp"
#include "rubble/units.hpp"
#include "rubble/world.hpp"

namespace rubble {

struct RunPlan;
// Limits of a run, checked before it starts (rubble run refuses more).
inline constexpr int kMaxThreads = 256;
inline constexpr std::int64_t kMaxRunSteps = 1'000'000'000'000;

struct RunOptions {
  std::string out_dir;     // writes out_dir/record.h5 and out_dir/record.xmf
  bool overwrite = false;  // replace an existing record
  int threads = 0;         // 0: the scenario's, else all cores
  std::string resume;      // continue this record from its last checkpoint
  // Start a new run (into out_dir, never the source's folder) from the full
  // state of frame from_frame of this record: the frames after it repeat
  // the source's bit for bit under the same scenario (physics keys equal).
  std::string from_record;
  std::int64_t from_frame = -1;
  std::int64_t max_steps = -1;  // stop early after this many steps (testing), -1 = all
  // Called after every run of at most 100 steps (and at each output frame
  // and checkpoint) with (step, total, simulated s); the caller rate-limits.
  std::function<void(std::int64_t, std::int64_t, double)> progress;
  std::function<void(const std::string&)> log;  // human-readable notes/warnings
  // Called with each frame as it is recorded (frame_of), in order, from the
  // stepping thread, with the run's plan and world (for its statics):
  // `rubble run` renders while it steps. Frame 0 is the first call unless
  // the run resumes.
  std::function<void(const RunPlan&, const World&, const RecordFrame&)> on_frame;
};

// What the run decided before stepping (also printed by --explain).
struct RunPlan {
  double dt = 0;
  std::string dt_source;           // e.g. "dt_hertz_fraction = 0.02 ... (default)"
  double steps_per_collision = 0;  // Hertz time of the lightest pair at the impact speed / dt
  std::int64_t total_steps = 0;
  Units units{};
  ImpactPlan impact{};
  bool has_impact = false;
  bool compute_stress = false;  // stress tensors at output frames
  int threads = 1;
  std::string aggregate;  // where the particles came from
};

struct RunResult {
  RunPlan plan;
  std::string record_path, xmf_path;
  std::int64_t steps = 0;
  double wall_seconds = 0;
  std::uint64_t state_hash = 0;
};

// "All cores": the worker threads a command uses when none is asked for
// (std::thread::hardware_concurrency(), at least 1).
int all_cores();

// The initial world of a scenario: its aggregate file, or formed from its
// distribution (reporting through log). The scenario's material (if its
// [material] table is present), effects and thread count are applied.
World initial_world(const Scenario& scenario, int threads,
                    const std::function<void(const std::string&)>& log = {});

// Decides dt, units, impact and step count for a world (no stepping).
RunPlan plan_run(const Scenario& scenario, const World& world, int threads);

// Frames a run of total_steps writes at a cadence of `every` steps: frame
// 0, every multiple of the cadence and the last step.
std::int64_t planned_frames(std::int64_t total_steps, std::int64_t every);

// Runs the scenario: builds (or resumes) the world, applies the impact,
// steps, writes frames at the output cadence and checkpoints, closes the
// record (rename) and writes the XDMF sidecar. Throws rubble::Error before
// touching anything if the record exists and !overwrite.
RunResult run_scenario(const Scenario& scenario, const RunOptions& options);

// The options of analyze_record() that the scenario's [analysis] table sets
// (the others at their defaults): how `rubble sweep` and `rubble reproduce`
// analyse the records of the scenarios they run.
RecordAnalysisOptions analysis_options_of(const Scenario& scenario);

}  // namespace rubble
