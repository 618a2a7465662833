// cmd_analyze.cpp — `rubble analyze RECORD.h5 [-o DIR] [--json]`: the
// library's analyze_record() (rubble/record_analysis.hpp) of a record or an
// aggregate, its files written into DIR (default out/analyze/<record stem>)
// and its summary printed.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "commands.hpp"
#include "output_folder.hpp"
#include "rubble/console/validate.hpp"
#include "rubble/error.hpp"
#include "rubble/folder_lock.hpp"
#include "rubble/record_analysis.hpp"

namespace rubble::cli {

namespace {

struct Options {
  std::string record;
  std::string out;    // output folder; empty: out/analyze/<record stem>
  bool json = false;  // print the JSON object instead of the summary
  RecordAnalysisOptions analysis;
};

void print_summary(const RecordAnalysis& a, const std::string& out) {
  const AnalysisSummary& s = a.summary;
  std::printf("%s: %d particles, %d frame%s -> %s\n", s.record.c_str(), s.particles, s.frames,
              s.frames == 1 ? "" : "s", out.c_str());
  std::printf("structure (frame 0):\n");
  std::printf("  filling fraction            %.4f   (convex-hull rule: %.4f)\n", s.filling_fraction,
              s.filling_fraction_hull);
  std::printf("  coordination (no rattlers)  %.3f   (all: %.3f, rattlers: %d)\n",
              s.coordination_no_rattlers, s.coordination_all, s.rattlers);
  std::printf("  tessellation rel. error     %.2e   (overlapping quadrons: %.3f%% of area)\n",
              s.tessellation_rel_error, 100 * s.overlapping_quadron_fraction);
  std::printf(
      "  particles with area <= 0    %d   (signed quadron sums: %d; sum of areas %+.2f%%)\n",
      s.nonpositive_area_count, s.nonpositive_signed_area_count, 100 * s.particle_area_excess);
  std::printf("  |Tr(sigma0)| median / max   %.4g / %.4g = %.4f\n", s.median_abs_trace,
              s.max_abs_trace, s.median_over_max_trace);
  std::printf("  P(|Tr| > %g)               %.4f   (tail scale %.4g, KS %.3f)\n", s.trace_threshold,
              s.p_trace_gt_100, s.tail_scale, s.tail_ks);
  std::printf("  R_g                         %.4g m = %.4g l0\n", s.radius_of_gyration_m,
              s.radius_of_gyration_l0);
  if (!s.has_propagation) return;
  std::printf(
      "impact: particle %d, u_impact = %.4g (%s), u_th = %.4g\n"
      "  frames %d, tau %.4g .. %.4g, D final %.4g, eta %.3f .. %.3f, scattered %d\n"
      "  response delay, non-chain - chain at the same distance: %.3g t0 "
      "(chains first in %d of %d distance bins)\n",
      s.impact_particle, s.u_impact, s.impact_source.c_str(), s.u_threshold, s.frames,
      a.frames.front().tau, s.tau_final, s.D_final, s.eta_min, s.eta_max, s.scattered_final,
      s.response_delay, s.response_delay_chain_first, s.response_delay_bins);
}

void run_analyze(const Options& opt) {
  const RecordAnalysis a = analyze_record(opt.record, opt.analysis);
  const std::string out = opt.out.empty() ? default_output_folder(opt.record, "analyze") : opt.out;
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) throw Error(out + ": cannot create folder: " + ec.message());
  const FolderLock lock(out);  // one writer per folder
  write_analysis(a, out);
  if (opt.json) {
    std::printf("%s\n", analysis_json(a.summary).c_str());
  } else {
    print_summary(a, out);
  }
}

}  // namespace

void add_analyze_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "analyze",
      "Quadron areas, particle stress, force chains and impact propagation measures of a record");
  auto opt = std::make_shared<Options>();
  RecordAnalysisOptions& a = opt->analysis;
  cmd->add_option("record", opt->record, "Record (.h5) written by rubble run / form")->required();
  cmd->add_option(
      "-o,--out", opt->out,
      "Output folder (default: out/analyze/<file stem>; for DIR/record.h5: out/analyze/DIR)");
  cmd->add_flag("--json", opt->json, "Print one JSON object instead of the summary");
  cmd->add_option("--alpha", a.alpha, "D(tau): u_th = alpha * u_impact")
      ->check(console::number_in(0, 1, true))
      ->capture_default_str();
  cmd->add_option("--u-threshold", a.u_threshold,
                  "D(tau): absolute u_th (v0 units), overrides --alpha")
      ->check(console::number_in(0, 1e12, true));
  cmd->add_option("--chain-fraction", a.chain_fraction,
                  "Force chains: top fraction of pre-impact |Tr(sigma0)|")
      ->check(console::number_in(0, 0.999))
      ->capture_default_str();
  cmd->add_option("--s1", a.s1, "eta: S1 = top fraction of pre-impact |Tr|")
      ->check(console::number_in(0.001, 1))
      ->capture_default_str();
  cmd->add_option("--s2", a.s2, "eta: S2 = top fraction of dynamic shear max(|s12|, |s21|)")
      ->check(console::number_in(0.001, 1))
      ->capture_default_str();
  cmd->add_option("--window-t0", a.window_t0, "u_w: T in t0 units")
      ->check(console::number_in(0, 1000, true))
      ->capture_default_str();
  cmd->add_option("--bin-width", a.bin_width, "Chain speeds: distance bin width (l0 units)")
      ->check(console::number_in(0, 1e6, true))
      ->capture_default_str();
  cmd->add_option("--trace-threshold", a.trace_threshold, "P(|Tr(sigma0)| > this)")
      ->check(console::number_in(0, 1e300))
      ->capture_default_str();
  cmd->add_option("--histogram-bins", a.histogram_bins, "|Tr| histogram bins")
      ->check(console::integer_in(1, 100000))
      ->capture_default_str();
  cmd->add_option("--impact-particle", a.impact_particle,
                  "Impacted particle (default: record attribute extra.impact.target, else guessed)")
      ->check(console::integer_in(0, 2147483647));
  cmd->add_option("--impact-direction", a.impact_direction, "Impact direction X Y")
      ->expected(2)
      ->check(console::number_in(-1e300, 1e300));
  cmd->add_option("--u-impact", a.u_impact, "Impact speed in v0 units")
      ->check(console::number_in(0, 1e12, true));
  cmd->callback([opt] { run_analyze(*opt); });
}

}  // namespace rubble::cli
