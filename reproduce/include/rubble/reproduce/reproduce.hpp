// reproduce.hpp — the paper reproduction behind `rubble reproduce`: the
// paper's scenarios run, analysed and drawn into figures, plots and
// REPORT.md (Huang et al., "Force chains bias the dynamic response to
// impacts in rubble-pile asteroids").
//
// Pieces (reproduce/src/): reproduction.cpp (the whole reproduction,
// run_reproduction), cases.cpp (scenarios -> records -> metrics),
// realizations.cpp (the claims over independently formed aggregates),
// chain1d.cpp (the 1D sphere-chain propagation-time law), figures.cpp
// (maps.cpp, plots.cpp, draw.cpp: maps, panels, plots, movie), report.cpp
// (REPORT.md).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "rubble/analysis.hpp"
#include "rubble/runner.hpp"
#include "rubble/units.hpp"

namespace rubble::reproduce {

using Log = std::function<void(const std::string&)>;

// What a reproduction runs and where it writes (the options of `rubble
// reproduce`).
struct ReproductionOptions {
  bool quick = false;               // every case on the small shipped aggregate
  std::string out = "media/paper";  // figures and REPORT.md
  std::string work;                 // records; default <repo>/out/reproduce[_quick]
  std::string repo;                 // repository root; default: found from the working folder
  std::vector<std::string> cases;   // subset of case keys (default: all)
  double duration_scale = 1;        // multiplies every run's duration
  int threads = 0;                  // 0: all cores
  int realizations = 1;             // of the bi-disperse aggregate (1: the shipped one)
  int chain_particles = 120;        // spheres in the 1D chain
  std::vector<double> chain_speeds{1, 10, 100, 1000};  // u_impact of the 1D chains (0: skip)
};

// Runs the paper's cases (and the bi-disperse ones on each further
// realization), the 1D-chain study and the figures, and writes
// <out>/REPORT.md; progress on stderr, the report's path on stdout. Locks
// the output and work folders for the whole run. Throws rubble::Error.
void run_reproduction(const ReproductionOptions& options);

// One of the paper's impact runs.
struct CaseSpec {
  std::string key;       // short id used in file names, e.g. "bidisp_u10"
  std::string scenario;  // scenarios/paper/<key>.toml
  std::string label;     // legend text, e.g. "a, u = 10"
};

struct CaseResult {
  CaseSpec spec;
  bool ran = false;
  std::string skipped;  // why the case did not run (empty if it ran)
  std::string note;     // e.g. "stand-in on the bi-disperse aggregate"
  std::string aggregate;
  std::string record;  // record.h5 of the run
  RunPlan plan;
  double wall_seconds = 0;  // run + analysis
  std::int64_t steps = 0;
  int particles = 0;
  Units units{};
  StructureReport structure;          // frame 0 (pre-impact)
  std::vector<FrameMetrics> metrics;  // every frame
  std::vector<std::uint8_t> chain;    // S1 (force chains)
  double radius_of_gyration = 0;      // m
  double u_threshold = 0;
  int impact_particle = -1;
  // The struck particle's mass over the mean particle mass; times
  // plan.impact.u_impact, the nondimensional impact momentum (m_bar v0) the
  // paper states.
  double impact_mass_over_mean = NAN;
  double impact_dir[2] = {0, 0};
  double impact_x = 0, impact_y = 0;  // pre-impact position (m)
  // PropagationAnalyzer::response_delay() over the run (t0 units, NaN if
  // no distance bin qualified) and its bins.
  double response_delay = NAN;
  int response_delay_bins = 0, response_delay_chain_first = 0;
  double distance_ceiling = NAN;  // PropagationAnalyzer::distance_ceiling() (R_g units)
};

struct CaseOptions {
  bool quick = false;
  // Non-empty: run the bi-disperse cases on this aggregate instead of the
  // one their scenario names (another realization); the other cases are
  // skipped.
  std::string bidisperse_aggregate;
  std::string repo;      // repository root (scenarios/ lives here)
  std::string work_dir;  // records go to work_dir/<key>/record.h5
  int threads = 0;
  double duration_scale = 1;  // multiplies [run] duration_t0 (quick runs)
  int gravity_every = 1;      // > 1: [effects] gravity_every (quick runs)
  Log log;
};

// The paper's scenarios, in the order they are run.
std::vector<CaseSpec> paper_cases();

// Runs one case (or records why it is skipped) and analyses its record.
CaseResult run_case(const CaseSpec& spec, const CaseOptions& options);

// The scenario text a run uses: the file's text with the aggregate replaced
// (quick runs; [impact] mass_over_mean then dropped, as a stand-in of
// another size distribution has no particle of that mass), the [[render]]
// tables removed (reproduce draws its own figures), [run] duration_t0 scaled
// and, for gravity_every > 1, gravity refreshed every that many steps.
// Exposed for the tests.
std::string adapt_scenario_text(const std::string& text, const std::string& aggregate,
                                double duration_scale, int gravity_every);

// Index of the frame whose tau is nearest `tau` (0 for no frames).
int nearest_frame(const CaseResult& c, double tau);

// ---------------------------------------------------- realizations

// Mean, sample standard deviation and 95% interval (Student t) of the finite
// values; n of them (no interval below 2).
struct Interval {
  int n = 0;
  double mean = NAN, sd = NAN, lo = NAN, hi = NAN;
};
Interval interval95(const std::vector<double>& values);

// What the paper says of a quantity, for judging an interval against it:
// above or below a bound a, inside the range [a, b], or the value a.
enum class ClaimKind { kNone, kAbove, kBelow, kRange, kValue };
struct PaperClaim {
  ClaimKind kind = ClaimKind::kNone;
  double a = 0, b = 0;
};
// "yes" when the 95% interval lies on the paper's side of its bound, inside
// its range or around its value; "no" when it lies wholly on the other side,
// outside the range or away from the value; "unresolved" when it straddles
// the bound or an edge of the range; "-" with no claim or no interval.
std::string verdict(const PaperClaim& claim, const Interval& in);

// S2 of a frame split by whether the response has reached its particles
// (FrameMetrics::eta_reached_*): the share not reached, and eta of each
// part (NaN for an empty part).
struct EtaSplit {
  double unreached_share = NAN, eta_unreached = NAN, eta_reached = NAN;
};

// The paper's claims measured on one realization (NaN: not measured).
inline constexpr std::array<double, 3> kShareTaus = {2.65e-4, 1.59e-3, 2.92e-3};
struct RealizationClaims {
  double coordination = NAN, filling = NAN, overlapping_quadron_fraction = NAN;
  double filling_hull = NAN;  // the convex-hull rule
  double p_trace_above_100 = NAN, median_over_max = NAN;
  double eta_min_u1 = NAN, eta_min_u1000 = NAN;
  // The same over the frames where S2 still holds >= 10% of its pre-impact
  // count (late in the u = 1000 run it is a handful of particles).
  double eta_min_u1000_sampled = NAN;
  EtaSplit eta_u1000_split;  // at the frame of eta_min_u1000_sampled
  // The same two with S1 ranked over all N (FrameMetrics::eta_all_n).
  double eta_min_u1_all_n = NAN, eta_min_u1000_sampled_all_n = NAN;
  double coordination_bulk = NAN;  // network particles off the outer boundary
  // u = 10: share of the movers (impacted particle excluded) that are chain
  // particles, and the share chance gives at the same distances, at the
  // paper's three frames.
  std::array<double, 3> chain_share{NAN, NAN, NAN}, chance_share{NAN, NAN, NAN};
  // The same for the responders (every particle that has moved by then,
  // at rest again or not): who the response reached first.
  std::array<double, 3> responder_share{NAN, NAN, NAN}, responder_chance{NAN, NAN, NAN};
  // u = 10: non-chain minus chain median response tau at the same distance.
  double response_delay = NAN;
  // u = 10: FrameMetrics::reach at the three frames.
  std::array<double, 3> reach{NAN, NAN, NAN};
  std::array<double, 4> rise_slope{NAN, NAN, NAN, NAN};  // a (u = 1), b, c, d
  // The rise slope of D over D's ceiling (CaseResult::distance_ceiling):
  // comparable between the surface point of a and the interior one of b-d.
  std::array<double, 4> rise_slope_over_ceiling{NAN, NAN, NAN, NAN};
  // Case c: the sector (1..8, ours: anticlockwise from the kick) with the
  // largest D early (tau 2.5e-4) and at the end of the run; 0 if none moves.
  int c_early_sector = 0, c_late_sector = 0;
};
RealizationClaims realization_claims(const std::vector<CaseResult>& cases, double time_scale);
// The case of that key if it ran, else nullptr.
const CaseResult* find_ran(const std::vector<CaseResult>& cases, const std::string& key);
// Minimum of eta over the frames after the impact (NaN if none, or no case),
// over the frames whose N(S2) is at least min_s2_fraction of frame 0's.
// all_n: of FrameMetrics::eta_all_n (S1 ranked over all N) instead of eta.
double eta_minimum(const CaseResult* c, double min_s2_fraction = 0, bool all_n = false);
// The frame of that minimum (nullptr if none).
const FrameMetrics* eta_minimum_frame(const CaseResult* c, double min_s2_fraction = 0,
                                      bool all_n = false);
EtaSplit eta_split(const FrameMetrics& f);
// The cases realization_claims() reads (a at u = 1, 10, 1000; b, c, d).
bool is_claim_case(const std::string& key);

// REPORT.md's section on the claims over realizations (labels: one per run).
std::string realization_report(const std::vector<RealizationClaims>& runs,
                               const std::vector<std::string>& labels);

// The aggregate scenarios/aggregates/<stem>.h5 of realization k (1: the
// shipped one; k > 1: the shipped scenario with seed + k - 1, formed by
// `rubble_exe form` into cache_dir unless a file formed from the same
// scenario text is there).
std::string realization_aggregate(int k, const std::string& stem, const std::string& repo,
                                  const std::string& cache_dir, const std::string& rubble_exe,
                                  int threads, const Log& log);

// ---------------------------------------------------------- 1D chains

struct ChainRun {
  double u_impact = 0;    // v0 units
  double embedding = 0;   // initial overlap / d
  double travel_tau = 0;  // time of the speed peak from particle `from` to `to` (t0 units)
  double peak_u_to = 0;   // peak speed at particle `to` / u_impact
};

struct ChainStudy {
  int particles = 0, from = 0, to = 0;
  double diameter = 0;  // m
  Units units{};        // v0, t0 used for u and tau
  std::vector<ChainRun> runs;
  std::vector<double> embeddings;  // distinct, ascending
  std::vector<double> exponents;   // fitted slope of log(travel) vs log(u), per embedding
  double wall_seconds = 0;
};

// Hertzian chains of equal spheres (no gravity) with an initial overlap of
// embedding * d, struck at one end with u_impact * v0 along the chain; the
// travel time of the velocity peak over a fixed stretch of the chain is
// fitted as a power law of u_impact per embedding (paper Sec. 4: -0.2).
ChainStudy chain_study(const Units& units, const std::vector<double>& u_impacts,
                       const std::vector<double>& embeddings, int particles, const Log& log);

// ---------------------------------------------------------- figures

struct FigureOptions {
  std::string out_dir;
  int width = 1280, height = 720;  // map panels
  int plot_width = 960, plot_height = 640;
  double time_scale = 1;  // run durations relative to the paper's (efficiency windows)
  Log log;
};

// A figure written: file name (relative to out_dir), one-line reading.
struct Figure {
  std::string file;
  std::string title;
  std::string reading;
};

// Draws every figure of the cases that ran and the chain study; returns them
// in report order.
std::vector<Figure> draw_figures(const std::vector<CaseResult>& cases, const ChainStudy& chain,
                                 const FigureOptions& options);

// Efficiency of propagation from D(tau): the mean rise slope D(tau_rise) /
// tau_rise and the plateau level (mean D over [plateau_lo, plateau_hi]).
struct Efficiency {
  double rise_slope = 0, plateau = 0;
};
Efficiency propagation_efficiency(const CaseResult& c, double tau_rise, double plateau_lo,
                                  double plateau_hi);

// Linear interpolation of D at tau over the case's frames.
double D_at(const CaseResult& c, double tau);

}  // namespace rubble::reproduce
