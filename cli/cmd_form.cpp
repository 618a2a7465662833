// cmd_form.cpp — `rubble form`: an aggregate by gravitational collapse.
#include <cstdio>
#include <filesystem>
#include <memory>

#include "commands.hpp"
#include "rubble/aggregate.hpp"
#include "rubble/console/progress.hpp"
#include "rubble/console/validate.hpp"
#include "rubble/error.hpp"
#include "rubble/folder_lock.hpp"
#include "rubble/record.hpp"
#include "rubble/runner.hpp"

namespace rubble::cli {

namespace {

// Writes `w` as an aggregate file (rubble::write_aggregate) and prints its
// summary.
void write_and_print(const World& w, const RecordMeta& meta, const std::string& out, bool force) {
  const AggregateSummary st = rubble::write_aggregate(w, meta, out, force);
  const Units& units = st.units;
  std::printf("aggregate: %s\n", out.c_str());
  std::printf("  particles                 %d\n", w.size());
  std::printf("  filling fraction          %.4f   (paper: 0.75-0.79; convex-hull rule %.4f)\n",
              st.filling_fraction, st.filling_fraction_hull);
  std::printf("  coordination (no rattl.)  %.3f    (paper: slightly above 3)\n",
              st.coordination_no_rattlers);
  std::printf("  rattlers                  %d\n", st.rattlers);
  std::printf("  l0 = %.4g m, t0 = %.4g s, v0 = %.4g m/s\n", units.l0, units.t0, units.v0);
}

// `rubble form --renumber IN -o OUT`: the particles of an existing aggregate
// in spatial order (what a formation now does as its last step), the
// metadata kept.
void renumber_aggregate(const std::string& in, const std::string& out, bool force, int threads) {
  const RecordReader reader(in);
  RecordMeta meta = reader.meta();
  // A run's record carries particle ids in its metadata (the impact's
  // target) and a clock: renumbering it would silently break both.
  if (meta.extra.count("formation_static") == 0) {
    throw Error(in +
                ": not an aggregate written by `rubble form` (no extra.formation_static): "
                "only aggregates are renumbered");
  }
  meta.world = {};  // the writer stores the world's own definition
  World w = reader.load_checkpoint(threads);
  w = renumber_particles(w, spatial_order(w.state()));
  w.reset_clock();
  write_and_print(w, meta, out, force);
  std::printf("  renumbered in spatial order from %s\n", in.c_str());
}

}  // namespace

void add_form_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "form", "Form an aggregate by gravitational collapse (nucleus + annulus, paper Sec. 3.1)");
  struct Options {
    std::string scenario, out, renumber;
    bool force = false;
    int threads = 0;
  };
  auto opt = std::make_shared<Options>();
  cmd->add_option("scenario", opt->scenario, "Scenario file with a [particles] distribution");
  cmd->add_option("-o,--output", opt->out, "Aggregate file to write (.h5)")->required();
  cmd->add_flag("--force", opt->force, "Replace an existing output file");
  cmd->add_option("--threads", opt->threads, "Worker threads (default: all cores)")
      ->check(console::integer_in(0, kMaxThreads));
  cmd->add_option("--renumber", opt->renumber,
                  "Instead of forming: write this aggregate (.h5) with its particles numbered "
                  "in spatial order, as a formation numbers them");
  cmd->callback([opt] {
    if (opt->scenario.empty() == opt->renumber.empty()) {
      throw Error("form: give a scenario to form an aggregate, or --renumber AGGREGATE.h5");
    }
    // One writer per folder, locked before the output is looked at.
    const FolderLock lock = lock_folder_of(opt->out);
    if (std::filesystem::exists(opt->out) && !opt->force) {
      throw Error(opt->out + ": exists; pass --force to replace it");
    }
    if (!opt->renumber.empty()) {
      renumber_aggregate(opt->renumber, opt->out, opt->force, opt->threads);
      return;
    }
    const Scenario sc = load_scenario(opt->scenario);
    if (sc.particles.distribution.empty()) {
      throw Error(opt->scenario + ": [particles] needs a distribution to form an aggregate");
    }
    const int threads = opt->threads > 0 ? opt->threads : 0;
    FormationReport report;
    console::Progress progress("form", 0);
    World w = form_aggregate(
        sc, threads > 0 ? threads : all_cores(), report, [&](const FormationStatus& st) {
          char extra[160];
          std::snprintf(
              extra, sizeof extra, "[%s] KE/|U0| = %.2e, network stable %lld steps, %d contacts",
              st.phase.c_str(), st.ke_ratio, static_cast<long long>(st.stable_for), st.contacts);
          progress.update(st.step, st.time, extra);
        });
    progress.finish(report.steps, report.sim_time);
    for (const std::string& l : report.log) std::printf("  %s\n", l.c_str());
    w.reset_clock();

    RecordMeta meta;
    meta.scenario_name = sc.name;
    meta.scenario_text = sc.text;
    meta.scenario_path = sc.path;
    meta.seed = sc.seed;
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.3f", report.wall_seconds);
    meta.extra["formation_wall_seconds"] = buf;
    meta.extra["formation_steps"] = std::to_string(report.steps);
    meta.extra["formation_static"] = report.reached_static ? "1" : "0";
    std::snprintf(buf, sizeof buf, "%.3e", report.final_ke_ratio);
    meta.extra["formation_final_ke_ratio"] = buf;
    write_and_print(w, meta, opt->out, opt->force);
    std::printf("  formation: %lld steps, %.4g s simulated, %.1f s wall\n",
                static_cast<long long>(report.steps), report.sim_time, report.wall_seconds);
    std::printf("  static                    %s (KE/|U0| regained from rest without drag: %.2e)\n",
                report.reached_static ? "yes" : "NO: a phase hit its time cap, see the log above",
                report.final_ke_ratio);
  });
}

}  // namespace rubble::cli
