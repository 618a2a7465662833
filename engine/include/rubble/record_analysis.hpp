// rubble/record_analysis.hpp — the analysis of a record in one call: the
// pre-impact structure of its first frame (quadron areas, particle stress,
// force chains) and, for records with more frames, the propagation measures
// of the impact (D, D per sector, u_w, eta, failures, scattered particles,
// chain speeds). `rubble analyze`, `rubble reproduce`, `rubble sweep` and the
// Python module all call analyze_record(), so they give the same numbers.
//
// Typical use:
//   rubble::RecordAnalysisOptions o;           // the options of `rubble analyze`
//   o.alpha = 0.02;
//   const rubble::RecordAnalysis a = rubble::analyze_record("out/run/record.h5", o);
//   a.summary.D_final;                         // every number of `--json`
//   rubble::write_analysis(a, "out/analyze/record");  // CSV, summary.json, analysis.h5
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "rubble/analysis.hpp"
#include "rubble/record.hpp"
#include "rubble/units.hpp"

namespace rubble {

struct RecordAnalysisOptions {
  // Structure (frame 0).
  double chain_fraction = 0.5;   // force chains: top fraction of pre-impact |Tr(sigma~0)|
  double trace_threshold = 100;  // P(|Tr(sigma~0)| > this)
  int histogram_bins = 40;       // bins of the |Tr| distribution
  // Propagation (see PropagationOptions).
  double alpha = 0.01;         // u_th = alpha * u_impact
  double u_threshold = 0;      // > 0: absolute u_th (v0 units), overrides alpha
  double s1 = 0.5, s2 = 0.3;   // eta: top fractions S1 (|Tr|) and S2 (shear)
  double window_t0 = 1.33e-4;  // u_w: T in t0 units
  double bin_width = 1.0;      // chain speeds: distance bin width (l0 units)
  // The impact, overriding the record's extra.impact.* (unset: the record's,
  // else guessed from the velocities of the first frames).
  int impact_particle = -1;              // < 0: unset
  std::vector<double> impact_direction;  // empty or (x, y)
  double u_impact = 0;                   // <= 0: unset
};

// Every number `rubble analyze --json` prints, by the JSON key's name.
struct AnalysisSummary {
  std::string record;  // the record's path as given
  int particles = 0, frames = 0;
  double filling_fraction = 0, coordination_all = 0, coordination_no_rattlers = 0;
  double filling_fraction_hull = 0;  // StructureReport::filling_fraction_hull
  double coordination_bulk = 0;      // network particles off the outer boundary
  int bulk_particles = 0, rattlers = 0;
  double tessellation_rel_error = 0, overlapping_quadron_fraction = 0, particle_area_excess = 0;
  int nonpositive_area_count = 0, nonpositive_signed_area_count = 0;
  double median_abs_trace = 0, max_abs_trace = 0, median_over_max_trace = 0;
  double p_trace_gt_100 = 0;  // P(|Tr| > trace_threshold), named for the default threshold
  double trace_threshold = 0, tail_scale = 0, tail_ks = 0;
  double radius_of_gyration_m = 0, radius_of_gyration_l0 = 0;
  double sigma0 = 0, t0 = 0, v0 = 0, l0 = 0;
  int components = 0, void_cells = 0;
  // Propagation (records with more than one frame).
  bool has_propagation = false;
  int impact_particle = -1;
  double u_impact = 0;
  std::string impact_source;  // "record", "command line", "guessed from ...", or a mix
  double u_threshold = 0, tau_final = 0, D_final = 0, eta_min = 0, eta_max = 0;
  int scattered_final = 0;
  // PropagationAnalyzer::response_delay() over the whole run: how much later
  // (t0 units) non-chain particles respond than chain particles at the same
  // distance (> 0: the chains lead), and over how many distance bins.
  double response_delay = 0;
  int response_delay_bins = 0, response_delay_chain_first = 0;
};

// One key of the summary: a number (NaN prints null) or a text.
struct SummaryField {
  const char* key;
  double number = 0;
  const std::string* text = nullptr;  // non-null: a string field
};
// The summary's keys in the order of summary.json (propagation keys only
// when it has them). The fields point into `s`.
std::vector<SummaryField> summary_fields(const AnalysisSummary& s);
// The numeric keys a summary with propagation has (what a sweep may tabulate).
const std::vector<std::string>& summary_number_keys();

struct RecordAnalysis {
  RecordAnalysisOptions options;  // as given
  AnalysisSummary summary;
  Units units{};  // the record's, or computed from frame 0 when it kept the defaults
  RecordStatic statics;
  RecordFrame first;          // frame 0 (the pre-impact state)
  StructureReport structure;  // of frame 0
  // Propagation (summary.has_propagation): the impact used and one entry
  // per frame, frame 0 included.
  ImpactRecord impact;
  std::vector<FrameMetrics> frames;
  // Positions (x, y interleaved, m) of each frame's scattered particles, in
  // the order of FrameMetrics::scattered.
  std::vector<std::vector<double>> scattered_positions;
  // PropagationAnalyzer::response_tau(): per particle, the tau it first
  // responded at (+inf: never; NaN: the impacted particle).
  std::vector<double> response_tau;
  double distance_ceiling = 0;        // PropagationAnalyzer::distance_ceiling() (R_g units)
  std::vector<std::uint8_t> chain;    // (N) S1, the force chains of the propagation
  double radius_of_gyration = 0;      // pre-impact R_g (m)
  double impact_x = 0, impact_y = 0;  // pre-impact position of the impacted particle (m)
};

// Analyses a record (see the top of this file). Throws rubble::Error naming
// the record for one without frames or contacts, an extra.impact.* value
// that is not a number, or (with more than one frame) an impact that can be
// told neither from the record, the options nor the velocities.
RecordAnalysis analyze_record(const std::string& path, const RecordAnalysisOptions& options);

// A frame's stress tensors (N x 4) times `scale` (1/sigma0: nondimensional):
// the stored ones, else computed from its contacts (quadron areas + paper
// eq. 3). Throws, naming `label`, if the frame has no stress and the record
// no contacts (has_contacts false).
void recorded_stress(const std::string& label, bool has_contacts, std::span<const double> radius,
                     std::span<const double> inertia, const RecordFrame& frame, double scale,
                     QuadronTessellation& scratch, std::vector<double>& out);
// The same for a frame of `rec`.
void record_frame_stress(const RecordReader& rec, const RecordFrame& frame, double scale,
                         QuadronTessellation& scratch, std::vector<double>& out);

// The summary as one JSON object on one line (summary.json, `--json`).
std::string analysis_json(const AnalysisSummary& summary);

// Writes the analysis into folder `dir` (created if missing): structure.csv,
// trace_histogram.csv, quadrons.csv, analysis.h5 (group /analysis),
// summary.json and, with propagation, propagation.csv, failures.csv,
// scattered.csv and chain_speeds.csv (the CSV headers name the columns).
void write_analysis(const RecordAnalysis& analysis, const std::string& dir);

}  // namespace rubble
