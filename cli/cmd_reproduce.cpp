// cmd_reproduce.cpp — `rubble reproduce [--quick] [-o DIR]`: the options of
// the paper reproduction (reproduce/: runs the paper's scenarios, analyses
// the records, draws the figures, plots and the movie, measures the 1D-chain
// law and writes REPORT.md with the paper's statistics next to ours).
#include <memory>

#include "commands.hpp"
#include "rubble/console/validate.hpp"
#include "rubble/reproduce/reproduce.hpp"
#include "rubble/runner.hpp"

namespace rubble::cli {

void add_reproduce_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "reproduce", "Run the paper's scenarios and write its figures, plots, movie and REPORT.md");
  auto opt = std::make_shared<reproduce::ReproductionOptions>();
  cmd->add_flag("--quick", opt->quick,
                "Every case on the small shipped aggregate (bidisperse_500.h5): a few minutes");
  cmd->add_option("-o,--output", opt->out, "Output folder for figures and REPORT.md")
      ->capture_default_str();
  cmd->add_option("--work", opt->work,
                  "Folder for the runs' records (default: out/reproduce or out/reproduce_quick)");
  cmd->add_option("--repo", opt->repo,
                  "Repository root holding scenarios/paper (default: found upwards)");
  cmd->add_option("--cases", opt->cases, "Only these cases (e.g. bidisp_u10 interior_c)");
  cmd->add_option("--duration-scale", opt->duration_scale,
                  "Multiply every run's duration (shorter test runs)")
      ->capture_default_str();
  cmd->add_option("--threads", opt->threads, "Worker threads (default: all cores)")
      ->check(console::integer_in(0, kMaxThreads));
  cmd->add_option("--realizations", opt->realizations,
                  "Independently formed bi-disperse aggregates the claims are measured on "
                  "(1: the shipped one; more are formed and cached under the work folder)")
      ->check(console::integer_in(1, 1000))
      ->capture_default_str();
  cmd->add_option("--chain-speeds", opt->chain_speeds,
                  "u_impact values of the 1D-chain study (0: skip it)")
      ->capture_default_str();
  cmd->add_option("--chain-particles", opt->chain_particles, "Spheres in the 1D chain")
      ->capture_default_str();
  cmd->callback([opt] { reproduce::run_reproduction(*opt); });
}

}  // namespace rubble::cli
