// realizations.cpp — the paper's claims as statistics over independently
// formed realizations of the bi-disperse aggregate: per realization one
// value of each claim's measure, then the mean and a 95% interval.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include "rubble/error.hpp"
#include "rubble/record.hpp"
#include "rubble/reproduce/reproduce.hpp"
#include "rubble/scenario.hpp"
#include "text.hpp"

extern char** environ;

namespace rubble::reproduce {

namespace {

// Two-sided 97.5% quantile of Student's t for `dof` degrees of freedom
// (tabulated to 30, the normal quantile beyond).
double t_quantile_975(int dof) {
  static constexpr std::array<double, 30> t = {
      12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
      2.201,  2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
      2.080,  2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042};
  if (dof < 1) return NAN;
  return dof <= 30 ? t[static_cast<std::size_t>(dof - 1)] : 1.960;
}

// The scenario text with its [scenario] seed set to `seed`.
std::string with_seed(const std::string& text, long long seed) {
  std::istringstream in(text);
  std::ostringstream out;
  std::string line;
  bool in_scenario = false, done = false;
  while (std::getline(in, line)) {
    const std::string t = trim(line);
    if (!t.empty() && t[0] == '[') {
      in_scenario = t == "[scenario]";
    } else if (in_scenario && line_key(line) == "seed") {
      out << "seed = " << seed << "\n";
      done = true;
      continue;
    }
    out << line << "\n";
  }
  if (!done) throw Error("realizations: the aggregate scenario has no [scenario] seed to vary");
  return out.str();
}

}  // namespace

std::string realization_aggregate(int k, const std::string& stem, const std::string& repo,
                                  const std::string& cache_dir, const std::string& rubble_exe,
                                  int threads, const Log& log) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(repo) / "scenarios" / "aggregates";
  const fs::path shipped = dir / (stem + ".h5");
  if (k <= 1) return shipped.string();
  const fs::path toml = dir / (stem + ".toml");
  const Scenario base = load_scenario(toml.string());
  const long long seed = static_cast<long long>(base.seed) + k - 1;
  const std::string text = with_seed(read_text(toml.string()), seed);
  const std::string name = stem + "_seed" + std::to_string(seed);
  const fs::path out_toml = fs::path(cache_dir) / (name + ".toml");
  const fs::path out_h5 = fs::path(cache_dir) / (name + ".h5");
  // Reuse a cached aggregate formed from exactly this scenario text (the
  // protocol and the seed); anything else is formed again.
  std::error_code ec;
  if (fs::exists(out_h5, ec)) {
    try {
      if (RecordReader(out_h5.string()).meta().scenario_text == text) {
        if (log) log("  realization " + std::to_string(k) + ": cached " + out_h5.string());
        return out_h5.string();
      }
    } catch (const Error&) {
      // unreadable: formed again below
    }
  }
  fs::create_directories(cache_dir, ec);
  if (ec) throw Error(cache_dir + ": cannot create: " + ec.message());
  {
    std::ofstream f(out_toml, std::ios::binary);
    f << text;
    if (!f) throw Error(out_toml.string() + ": cannot write");
  }
  if (log) log("  realization " + std::to_string(k) + ": forming " + out_h5.string());
  // A formation of its own process: `rubble form` writes the aggregate file
  // exactly as for the shipped ones (same writer, same metadata).
  // Formed under a name of this process's own and renamed when complete: a
  // formation is deterministic, so another process forming the same
  // realization at the same time writes the same bits to its own file.
  const fs::path tmp = fs::path(cache_dir) / (name + "." + std::to_string(::getpid()) + ".h5");
  std::vector<std::string> args = {rubble_exe, "form",       out_toml.string(),
                                   "-o",       tmp.string(), "--force"};
  if (threads > 0) {
    args.push_back("--threads");
    args.push_back(std::to_string(threads));
  }
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, rubble_exe.c_str(), nullptr, nullptr, argv.data(), environ) != 0) {
    throw Error("realization: cannot start " + rubble_exe);
  }
  int status = 0;
  if (waitpid(pid, &status, 0) < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw Error("realization " + std::to_string(k) + ": `rubble form " + out_toml.string() +
                "` failed");
  }
  fs::rename(tmp, out_h5, ec);
  if (ec) throw Error(out_h5.string() + ": cannot rename the formed aggregate: " + ec.message());
  return out_h5.string();
}

const CaseResult* find_ran(const std::vector<CaseResult>& cases, const std::string& key) {
  for (const CaseResult& c : cases) {
    if (c.spec.key == key && c.ran) return &c;
  }
  return nullptr;
}

const FrameMetrics* eta_minimum_frame(const CaseResult* c, double min_s2_fraction, bool all_n) {
  if (!c || c->metrics.empty()) return nullptr;
  const double min_count = min_s2_fraction * c->metrics.front().eta_count;
  const FrameMetrics* best = nullptr;
  for (const FrameMetrics& f : c->metrics) {
    const double eta = all_n ? f.eta_all_n : f.eta;
    if (f.tau <= 0 || std::isnan(eta) || f.eta_count < min_count) continue;
    if (!best || eta < (all_n ? best->eta_all_n : best->eta)) best = &f;
  }
  return best;
}

double eta_minimum(const CaseResult* c, double min_s2_fraction, bool all_n) {
  const FrameMetrics* f = eta_minimum_frame(c, min_s2_fraction, all_n);
  return f ? (all_n ? f->eta_all_n : f->eta) : NAN;
}

EtaSplit eta_split(const FrameMetrics& f) {
  EtaSplit e;
  const int n2 = f.eta_count, reached = f.eta_reached_count;
  const int n12 = static_cast<int>(std::lround(f.eta * n2));
  if (n2 > 0) e.unreached_share = static_cast<double>(n2 - reached) / n2;
  if (reached > 0) e.eta_reached = static_cast<double>(f.eta_reached_s1) / reached;
  if (n2 > reached) e.eta_unreached = static_cast<double>(n12 - f.eta_reached_s1) / (n2 - reached);
  return e;
}

Interval interval95(const std::vector<double>& values) {
  Interval r;
  double sum = 0;
  for (double v : values) {
    if (std::isfinite(v)) {
      sum += v;
      ++r.n;
    }
  }
  if (r.n == 0) return r;
  r.mean = sum / r.n;
  if (r.n < 2) return r;
  double ss = 0;
  for (double v : values) {
    if (std::isfinite(v)) ss += (v - r.mean) * (v - r.mean);
  }
  r.sd = std::sqrt(ss / (r.n - 1));
  const double half = t_quantile_975(r.n - 1) * r.sd / std::sqrt(static_cast<double>(r.n));
  r.lo = r.mean - half;
  r.hi = r.mean + half;
  return r;
}

bool is_claim_case(const std::string& key) {
  for (const char* k :
       {"bidisp_u1", "bidisp_u10", "bidisp_u1000", "interior_b", "interior_c", "interior_d"}) {
    if (key == k) return true;
  }
  return false;
}

RealizationClaims realization_claims(const std::vector<CaseResult>& cases, double time_scale) {
  RealizationClaims r;
  const CaseResult* base = find_ran(cases, "bidisp_u10");
  if (!base) base = find_ran(cases, "bidisp_u1");
  if (base) {
    const StructureReport& s = base->structure;
    r.coordination = s.coordination_no_rattlers;
    r.coordination_bulk = s.coordination_bulk;
    r.filling = s.filling_fraction;
    r.filling_hull = s.filling_fraction_hull;
    r.p_trace_above_100 = s.p_trace_above;
    r.median_over_max = s.median_over_max;
    r.overlapping_quadron_fraction = s.tessellation.overlap_fraction();
  }
  r.eta_min_u1 = eta_minimum(find_ran(cases, "bidisp_u1"));
  r.eta_min_u1000 = eta_minimum(find_ran(cases, "bidisp_u1000"));
  r.eta_min_u1000_sampled = eta_minimum(find_ran(cases, "bidisp_u1000"), 0.1);
  if (const FrameMetrics* f = eta_minimum_frame(find_ran(cases, "bidisp_u1000"), 0.1)) {
    r.eta_u1000_split = eta_split(*f);
  }
  r.eta_min_u1_all_n = eta_minimum(find_ran(cases, "bidisp_u1"), 0, true);
  r.eta_min_u1000_sampled_all_n = eta_minimum(find_ran(cases, "bidisp_u1000"), 0.1, true);
  if (const CaseResult* u10 = find_ran(cases, "bidisp_u10")) {
    for (std::size_t k = 0; k < kShareTaus.size(); ++k) {
      const FrameMetrics& f =
          u10->metrics[static_cast<std::size_t>(nearest_frame(*u10, kShareTaus[k] * time_scale))];
      if (f.moving_response > 0) {
        r.chain_share[k] = static_cast<double>(f.moving_chain) / f.moving_response;
        r.chance_share[k] = f.moving_chain_chance / f.moving_response;
      }
      r.reach[k] = f.reach;
      if (f.responded_response > 0) {
        r.responder_share[k] = static_cast<double>(f.responded_chain) / f.responded_response;
        r.responder_chance[k] = f.responded_chain_chance / f.responded_response;
      }
    }
    r.response_delay = u10->response_delay;
  }
  if (const CaseResult* c = find_ran(cases, "interior_c")) {
    auto leading = [](const FrameMetrics& f) {
      const auto it = std::max_element(f.D_sector.begin(), f.D_sector.end());
      return *it > 0 ? static_cast<int>(it - f.D_sector.begin()) + 1 : 0;
    };
    r.c_early_sector =
        leading(c->metrics[static_cast<std::size_t>(nearest_frame(*c, 2.5e-4 * time_scale))]);
    r.c_late_sector = leading(c->metrics.back());
  }
  const CaseResult* abcd[] = {find_ran(cases, "bidisp_u1"), find_ran(cases, "interior_b"),
                              find_ran(cases, "interior_c"), find_ran(cases, "interior_d")};
  for (int k = 0; k < 4; ++k) {
    if (abcd[k]) {
      const auto q = static_cast<std::size_t>(k);
      r.rise_slope[q] =
          propagation_efficiency(*abcd[k], 2e-3 * time_scale, 3e-3 * time_scale, 4e-3 * time_scale)
              .rise_slope;
      r.rise_slope_over_ceiling[q] = r.rise_slope[q] / abcd[k]->distance_ceiling;
    }
  }
  return r;
}

std::string verdict(const PaperClaim& claim, const Interval& in) {
  if (claim.kind == ClaimKind::kNone || in.n < 2 || !std::isfinite(in.lo) ||
      !std::isfinite(in.hi)) {
    return "-";
  }
  switch (claim.kind) {
    case ClaimKind::kAbove:
      return in.lo > claim.a ? "yes" : in.hi < claim.a ? "**no**" : "unresolved";
    case ClaimKind::kBelow:
      return in.hi < claim.a ? "yes" : in.lo > claim.a ? "**no**" : "unresolved";
    case ClaimKind::kRange:
      if (in.lo >= claim.a && in.hi <= claim.b) return "yes";
      return in.hi < claim.a || in.lo > claim.b ? "**no**" : "unresolved";
    case ClaimKind::kValue:
      return in.lo <= claim.a && claim.a <= in.hi ? "yes" : "**no**";
    case ClaimKind::kNone:
      break;
  }
  return "-";
}

std::string realization_report(const std::vector<RealizationClaims>& runs,
                               const std::vector<std::string>& labels) {
  std::ostringstream md;
  const int k = static_cast<int>(runs.size());
  md << "## The claims over " << k << " realization" << (k == 1 ? "" : "s") << "\n\n";
  md << "Each realization is the bi-disperse N = 3000 aggregate formed with its own seed by the "
        "shipped protocol (`scenarios/aggregates/bidisperse_3000.toml`): "
     <<
      [&] {
        std::string s;
        for (const std::string& l : labels) s += (s.empty() ? "" : ", ") + l;
        return s;
      }()
     << ". The cases the claims are measured on (a at u = 1, 10, 1000; b, c, d) run on each. "
        "Intervals are mean +- t(0.975, K-1) s / sqrt(K). Agrees (interval): yes when the "
        "interval lies on the paper's side of its bound, inside its range or around its "
        "value (a value the paper gives alone is tested as exact, stricter than the first "
        "table's factors); no when it lies wholly on the other side, outside, or away from "
        "it; unresolved when it straddles a bound or an edge"
     << (k < 2 ? " (one realization: no interval; `rubble reproduce --realizations 5`)" : "")
     << ".\n\n";
  md << "| claim | paper | mean | 95% interval | agrees (interval) | per realization |\n"
        "|---|---|---|---|---|---|\n";
  // The paper's side of each row, for the verdict column (REPORT's first
  // table reads the same words: "slightly above 3" as (3, 3.6), "about 1/3"
  // as +-25%).
  const PaperClaim none, above3{ClaimKind::kRange, 3.0, 3.6},
      filling{ClaimKind::kRange, 0.75, 0.79}, above0{ClaimKind::kAbove, 0.0};
  auto row = [&](const std::string& name, const std::string& paper, const PaperClaim& claim,
                 const char* f, auto&& get) {
    std::vector<double> v;
    for (const RealizationClaims& r : runs) v.push_back(get(r));
    const Interval in = interval95(v);
    std::string each;
    for (double x : v) each += (each.empty() ? "" : ", ") + num(f, x);
    const std::string said = verdict(claim, in);
    md << "| " << name << " | " << paper << " | " << num(f, in.mean) << " | "
       << (in.n >= 2 ? "[" + num(f, in.lo) + ", " + num(f, in.hi) + "]" : "-") << " | " << said
       << " | " << each << " |\n";
    return said;
  };
  row("coordination Z (no rattlers)", "slightly above 3", above3, "%.3f",
      [](const RealizationClaims& r) { return r.coordination; });
  row("bulk coordination (network particles off the outer boundary)", "slightly above 3", above3,
      "%.3f", [](const RealizationClaims& r) { return r.coordination_bulk; });
  row("filling fraction (boundary polygon)", "0.75 - 0.79", filling, "%.3f",
      [](const RealizationClaims& r) { return r.filling; });
  row("filling fraction (convex hull of the disks)", "0.75 - 0.79", filling, "%.3f",
      [](const RealizationClaims& r) { return r.filling_hull; });
  row("overlapping quadrons (area fraction)", "< 0.0022", {ClaimKind::kBelow, 0.0022}, "%.4f",
      [](const RealizationClaims& r) { return r.overlapping_quadron_fraction; });
  const std::string p_trace_verdict =
      row("P(\\|Tr(sigma0)\\| > 100)", "0.0073", {ClaimKind::kValue, 0.0073}, "%.4f",
          [](const RealizationClaims& r) { return r.p_trace_above_100; });
  row("median / max of \\|Tr(sigma0)\\|", "0.054", {ClaimKind::kValue, 0.054}, "%.4f",
      [](const RealizationClaims& r) { return r.median_over_max; });
  row("eta minimum, u_impact = 1", "> 0.95", {ClaimKind::kAbove, 0.95}, "%.3f",
      [](const RealizationClaims& r) { return r.eta_min_u1; });
  row("eta minimum, u_impact = 1000", "> 0.72", {ClaimKind::kAbove, 0.72}, "%.3f",
      [](const RealizationClaims& r) { return r.eta_min_u1000; });
  row("eta minimum, u_impact = 1000, frames with N(S2) >= 10% of its pre-impact count", "> 0.72",
      {ClaimKind::kAbove, 0.72}, "%.3f",
      [](const RealizationClaims& r) { return r.eta_min_u1000_sampled; });
  // Who makes that minimum: S2 split into the particles the response has
  // reached (faster than u_th at this frame or before) and the rest.
  row("u = 1000, frame of that minimum: share of S2 not reached by the response", "-", none, "%.3f",
      [](const RealizationClaims& r) { return r.eta_u1000_split.unreached_share; });
  row("u = 1000, frame of that minimum: eta of the part of S2 not reached", "-", none, "%.3f",
      [](const RealizationClaims& r) { return r.eta_u1000_split.eta_unreached; });
  row("u = 1000, frame of that minimum: eta of the part of S2 reached", "-", none, "%.3f",
      [](const RealizationClaims& r) { return r.eta_u1000_split.eta_reached; });
  row("eta minimum, u_impact = 1, S1 ranked over all N", "> 0.95", {ClaimKind::kAbove, 0.95},
      "%.3f", [](const RealizationClaims& r) { return r.eta_min_u1_all_n; });
  row("eta minimum, u_impact = 1000, N(S2) >= 10%, S1 ranked over all N", "> 0.72",
      {ClaimKind::kAbove, 0.72}, "%.3f",
      [](const RealizationClaims& r) { return r.eta_min_u1000_sampled_all_n; });
  for (std::size_t t = 0; t < kShareTaus.size(); ++t) {
    const std::string tau = num("%.3g", kShareTaus[t]);
    row("u = 10, tau " + tau + ": movers on chains", "the response rides the chains", none, "%.3f",
        [t](const RealizationClaims& r) { return r.chain_share[t]; });
    row("u = 10, tau " + tau + ": chance level, same distances", "-", none, "%.3f",
        [t](const RealizationClaims& r) { return r.chance_share[t]; });
    row("u = 10, tau " + tau + ": movers on chains - chance", "> 0", above0, "%.3f",
        [t](const RealizationClaims& r) { return r.chain_share[t] - r.chance_share[t]; });
  }
  // Who the response reached, not who still moves: a chain particle that
  // responded first and is at rest again still counts.
  for (std::size_t t = 0; t < kShareTaus.size(); ++t) {
    const std::string tau = num("%.3g", kShareTaus[t]);
    row("u = 10, tau " + tau + ": responders so far on chains - chance", "> 0", above0, "%.3f",
        [t](const RealizationClaims& r) { return r.responder_share[t] - r.responder_chance[t]; });
  }
  for (std::size_t t = 0; t < kShareTaus.size(); ++t) {
    // "about 1/3" at the paper's frame, read as +-25% (as the first table).
    const PaperClaim third{ClaimKind::kRange, 0.25, 1.0 / 3 * 1.25};
    row("u = 10, tau " + num("%.3g", kShareTaus[t]) +
            ": reach (95th percentile distance reached / extent from the impact point)",
        t == 2 ? "about 1/3 of the cluster" : "-", t == 2 ? third : none, "%.3f",
        [t](const RealizationClaims& r) { return r.reach[t]; });
  }
  row("u = 10: response delay, non-chain - chain median at the same distance (t0)",
      "> 0 (non-chain particles respond with a delay)", above0, "%.2e",
      [](const RealizationClaims& r) { return r.response_delay; });
  static const char* names[] = {"a", "b", "c", "d"};
  for (std::size_t c = 0; c < 4; ++c) {
    row(std::string("rise slope D(2e-3)/2e-3, ") + names[c], "b > c > a > d", none, "%.2f",
        [c](const RealizationClaims& r) { return r.rise_slope[c]; });
  }
  // The ordering as pairwise differences: each of b > c, c > a, a > d holds
  // when its interval lies above zero.
  const std::array<std::pair<std::size_t, std::size_t>, 3> pairs = {{{1, 2}, {2, 0}, {0, 3}}};
  for (const auto& pair : pairs) {
    // Named copies: clang before 16 cannot capture structured bindings.
    const std::size_t hi = pair.first, lo = pair.second;
    row(std::string("rise slope ") + names[hi] + " - " + names[lo], "> 0", above0, "%.2f",
        [hi, lo](const RealizationClaims& r) { return r.rise_slope[hi] - r.rise_slope[lo]; });
  }
  // The same with each D over its own ceiling (the surface point of a sees
  // the aggregate farther off than the interior point of b, c, d).
  for (const auto& pair : pairs) {
    const std::size_t hi = pair.first, lo = pair.second;
    row(std::string("rise slope over D's ceiling, ") + names[hi] + " - " + names[lo], "> 0", above0,
        "%.2f", [hi, lo](const RealizationClaims& r) {
          return r.rise_slope_over_ceiling[hi] - r.rise_slope_over_ceiling[lo];
        });
  }
  // Sectors of case c. The paper numbers its sectors in a fixed frame
  // (Fig. 4a): its chain runs into sector 5 with the kick 60 degrees
  // clockwise of it, and sectors 1, 7, 8 lie opposite the kick. Ours count
  // anticlockwise from the kick, where the chain is in sector 2: the
  // paper's number is ours + 3 (mod 8) for this geometry.
  auto paper_sector = [](int s) { return s == 0 ? 0 : (s + 2) % 8 + 1; };
  std::string early, late;
  for (const RealizationClaims& r : runs) {
    early += (early.empty() ? "" : ", ") + std::to_string(r.c_early_sector) + " (" +
             std::to_string(paper_sector(r.c_early_sector)) + ")";
    late += (late.empty() ? "" : ", ") + std::to_string(r.c_late_sector) + " (" +
            std::to_string(paper_sector(r.c_late_sector)) + ")";
  }
  md << "| case c: sector with the largest D at tau 2.5e-4, ours (paper's numbering) | 5 | - | - | "
        "- | "
     << early << " |\n";
  md << "| case c: sector with the largest D at the end, ours (paper's numbering) | 4, then 3 | - "
        "| - | - | "
     << late << " |\n";
  md << "\nOur sectors count anticlockwise from the kick (sector 1 = [0, 45) degrees); the "
        "paper's are fixed in its figure, with the chain of case c in its sector 5 and sectors "
        "1, 7, 8 opposite the kick, i.e. ours + 3 (mod 8).\n\n";
  if (p_trace_verdict == "**no**") {
    // The first table judges one aggregate within a factor 2; over the
    // realizations the paper's value falls outside the interval.
    double lo = INFINITY, hi = -INFINITY;
    for (const RealizationClaims& r : runs) {
      lo = std::min(lo, r.p_trace_above_100);
      hi = std::max(hi, r.p_trace_above_100);
    }
    md << "P(\\|Tr\\| > 100) reads no over the realizations (" << num("%.4f", lo) << "-"
       << num("%.4f", hi)
       << ", the paper 0.0073) though one aggregate is within the first table's factor 2: the "
          "share above an absolute level follows the breadth of the \\|Tr\\| distribution, "
          "as median/max does (its reason in the first table); the earlier loose packing "
          "(Z 2.76) had 0.0076 (bench/results/formation-2026-12-19.md).\n\n";
  }
  return md.str();
}

}  // namespace rubble::reproduce
