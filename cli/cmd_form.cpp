// cmd_form.cpp — `rubble form`: an aggregate by gravitational collapse.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <thread>

#include "commands.hpp"
#include "progress.hpp"
#include "rubble/aggregate.hpp"
#include "rubble/analysis.hpp"
#include "rubble/error.hpp"
#include "rubble/record.hpp"
#include "rubble/runner.hpp"

namespace rubble::cli {

void add_form_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "form", "Form an aggregate by gravitational collapse (nucleus + annulus, paper Sec. 3.1)");
  struct Options {
    std::string scenario, out;
    bool force = false;
    int threads = 0;
  };
  auto opt = std::make_shared<Options>();
  cmd->add_option("scenario", opt->scenario, "Scenario file with a [particles] distribution")
      ->required();
  cmd->add_option("-o,--output", opt->out, "Aggregate file to write (.h5)")->required();
  cmd->add_flag("--force", opt->force, "Replace an existing output file");
  cmd->add_option("--threads", opt->threads, "Worker threads (default: all cores)");
  cmd->callback([opt] {
    const Scenario sc = load_scenario(opt->scenario);
    if (sc.particles.distribution.empty()) {
      throw Error(opt->scenario + ": [particles] needs a distribution to form an aggregate");
    }
    if (std::filesystem::exists(opt->out) && !opt->force) {
      throw Error(opt->out + ": exists; pass --force to replace it");
    }
    const int threads = opt->threads > 0 ? opt->threads : 0;
    FormationReport report;
    Progress progress("form", 0);
    World w = form_aggregate(
        sc,
        threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency())),
        report, [&](const FormationStatus& st) {
          char extra[160];
          std::snprintf(
              extra, sizeof extra, "[%s] KE/|U0| = %.2e, network stable %lld steps, %d contacts",
              st.phase.c_str(), st.ke_ratio, static_cast<long long>(st.stable_for), st.contacts);
          progress.update(st.step, st.time, extra);
        });
    progress.finish(report.steps, report.sim_time);
    for (const std::string& l : report.log) std::printf("  %s\n", l.c_str());
    w.reset_clock();

    // Structure of the result (paper checks: filling 0.75-0.79, Z > 3).
    const StateView s = w.state();
    const Units units = compute_units(s.x, s.y, s.radius, s.mass, w.def().gravitational_constant);
    const StructureReport st = analyze_structure(
        {s.x, s.y, s.radius, s.mass, s.inertia, s.omega, s.torque, w.contacts(), units}, {});

    RecordMeta meta;
    meta.scenario_name = sc.name;
    meta.scenario_text = sc.text;
    meta.scenario_path = sc.path;
    meta.seed = sc.seed;
    meta.units = units;
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.3f", report.wall_seconds);
    meta.extra["formation_wall_seconds"] = buf;
    meta.extra["formation_steps"] = std::to_string(report.steps);
    meta.extra["formation_static"] = report.reached_static ? "1" : "0";
    std::snprintf(buf, sizeof buf, "%.3e", report.final_ke_ratio);
    meta.extra["formation_final_ke_ratio"] = buf;
    std::snprintf(buf, sizeof buf, "%.6f", st.filling_fraction);
    meta.extra["filling_fraction"] = buf;
    std::snprintf(buf, sizeof buf, "%.6f", st.coordination_no_rattlers);
    meta.extra["coordination_no_rattlers"] = buf;
    std::vector<double> stress;
    std::vector<std::int32_t> coordination;
    frame_stress(w, stress, coordination);
    RecordWriter rec(opt->out, meta, w, {true, true, true}, opt->force);
    rec.append_frame(w, &stress, &coordination);
    rec.write_checkpoint(w);
    rec.close();

    std::printf("aggregate: %s\n", opt->out.c_str());
    std::printf("  particles                 %d\n", w.size());
    std::printf("  filling fraction          %.4f   (paper: 0.75-0.79)\n", st.filling_fraction);
    std::printf("  coordination (no rattl.)  %.3f    (paper: slightly above 3)\n",
                st.coordination_no_rattlers);
    std::printf("  rattlers                  %d\n", st.rattlers);
    std::printf("  l0 = %.4g m, t0 = %.4g s, v0 = %.4g m/s\n", units.l0, units.t0, units.v0);
    std::printf("  formation: %lld steps, %.4g s simulated, %.1f s wall\n",
                static_cast<long long>(report.steps), report.sim_time, report.wall_seconds);
    std::printf("  static                    %s (KE/|U0| regained from rest without drag: %.2e)\n",
                report.reached_static ? "yes" : "NO: a phase hit its time cap, see the log above",
                report.final_ke_ratio);
  });
}

}  // namespace rubble::cli
