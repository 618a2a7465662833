// accuracy_command.cpp — `rubble bench accuracy`: what accuracy costs in time.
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
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "accuracy_bench.hpp"
#include "measure.hpp"
#include "rubble/accuracy.hpp"
#include "rubble/bench/commands.hpp"
#include "rubble/console/validate.hpp"
#include "rubble/error.hpp"
#include "rubble/runner.hpp"

namespace rubble::bench {

namespace {

namespace fs = std::filesystem;
using namespace accuracy;  // NOLINT: this command's own pieces

// The row of one setting: `measure` runs it and fills the row; a setting
// that fails is a row saying why (the reference must not fail: without it
// no row means anything). The load average is taken when the row is done.
template <class Measure>
void add_row(const Setting& st, const Options& o, std::vector<Row>& rows, Measure&& measure) {
  Row row;
  row.setting = st;
  try {
    measure(row);
  } catch (const Error& e) {
    if (st.knob == "reference") throw;
    row.ok = false;
    row.error = e.what();
  }
  row.load = load_average();
  rows.push_back(row);
  if (!o.json) print_row(row);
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
    add_row(st, o, rows, [&](Row& row) {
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
    });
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
      add_row(st, o, rows, [&](Row& row) {
        run_formation(st, o, formation_n, row);
        if (st.knob == "reference") {
          fref_wall = row.time;
          fref_fill = row.filling;
          fref_z = row.coordination;
        }
        row.speedup = fref_wall / row.time;
        row.filling_dev = row.filling - fref_fill;
        row.coordination_dev = row.coordination - fref_z;
      });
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

void add_accuracy_command(CLI::App& bench) {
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
      ->check(console::integer_in(1, kMaxThreads))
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

}  // namespace rubble::bench
