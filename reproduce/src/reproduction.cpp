// reproduction.cpp — the whole reproduction (run_reproduction): the
// paper's cases, the claims over further realizations, the 1D chains, the
// figures and REPORT.md, in that order.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "report.hpp"
#include "rubble/error.hpp"
#include "rubble/folder_lock.hpp"
#include "rubble/reproduce/reproduce.hpp"

namespace rubble::reproduce {

namespace {

namespace fs = std::filesystem;

// The repository root: the first folder holding scenarios/paper, looked for
// upwards from the working folder, then from the executable.
std::string find_repo(const std::string& given) {
  if (!given.empty()) {
    if (!fs::is_directory(fs::path(given) / "scenarios" / "paper")) {
      throw Error(given + ": no scenarios/paper folder (--repo)");
    }
    return fs::absolute(given).string();
  }
  std::error_code ec;
  for (fs::path start :
       {fs::current_path(), fs::read_symlink("/proc/self/exe", ec).parent_path()}) {
    for (fs::path p = start; !p.empty(); p = p.parent_path()) {
      if (fs::is_directory(p / "scenarios" / "paper")) return p.string();
      if (p == p.parent_path()) break;
    }
  }
  throw Error("cannot find scenarios/paper above the working folder; pass --repo DIR");
}

}  // namespace

void run_reproduction(const ReproductionOptions& opt) {
  const auto wall0 = std::chrono::steady_clock::now();
  const std::string repo = find_repo(opt.repo);
  const fs::path out = fs::absolute(opt.out);
  const fs::path work = fs::absolute(
      opt.work.empty() ? (fs::path(repo) / "out" / (opt.quick ? "reproduce_quick" : "reproduce"))
                       : fs::path(opt.work));
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw Error(out.string() + ": cannot create output folder: " + ec.message());
  fs::create_directories(work, ec);
  if (ec) throw Error(work.string() + ": cannot create work folder: " + ec.message());
  // One writer per folder (the runs lock their own folders under work/).
  const FolderLock out_lock(out.string()), work_lock(work.string());
  const Log log = [](const std::string& m) { std::fprintf(stderr, "%s\n", m.c_str()); };

  CaseOptions co;
  co.quick = opt.quick;
  co.repo = repo;
  co.work_dir = work.string();
  co.threads = opt.threads;
  co.duration_scale = opt.duration_scale;
  // Quick runs refresh self-gravity every 10 steps: over a run of 0.006 t0
  // the field changes by far less than the contact forces (particles move
  // ~1e-4 l0), and the tree costs ~10x the contacts for N = 500.
  co.gravity_every = opt.quick ? 10 : 1;
  co.log = log;
  std::vector<CaseResult> cases;
  for (const CaseSpec& spec : paper_cases()) {
    if (!opt.cases.empty() &&
        std::find(opt.cases.begin(), opt.cases.end(), spec.key) == opt.cases.end()) {
      continue;
    }
    std::fprintf(stderr, "case %s\n", spec.key.c_str());
    cases.push_back(run_case(spec, co));
    const CaseResult& c = cases.back();
    if (!c.ran) std::fprintf(stderr, "  skipped: %s\n", c.skipped.c_str());
  }

  // The claims over realizations: the shipped aggregate's cases above, then
  // the bi-disperse cases on each further realization.
  std::vector<RealizationClaims> claims{realization_claims(cases, opt.duration_scale)};
  const std::string stem = opt.quick ? "bidisperse_500" : "bidisperse_3000";
  std::vector<std::string> labels{stem + ".h5 (shipped)"};
  std::error_code exe_ec;
  const std::string exe = fs::read_symlink("/proc/self/exe", exe_ec).string();
  for (int k = 2; k <= opt.realizations; ++k) {
    std::fprintf(stderr, "realization %d of %d\n", k, opt.realizations);
    const std::string agg = realization_aggregate(k, stem, repo, (work / "realizations").string(),
                                                  exe, opt.threads, log);
    CaseOptions rk = co;
    rk.quick = false;
    rk.bidisperse_aggregate = agg;
    rk.work_dir = (work / ("realization_" + std::to_string(k))).string();
    std::vector<CaseResult> rc;
    for (const CaseSpec& spec : paper_cases()) {
      if (!opt.cases.empty() &&
          std::find(opt.cases.begin(), opt.cases.end(), spec.key) == opt.cases.end()) {
        continue;
      }
      // Only the cases the claims are measured on (u = 100 adds none).
      if (!is_claim_case(spec.key)) continue;
      CaseResult c = run_case(spec, rk);
      if (c.ran) rc.push_back(std::move(c));
    }
    claims.push_back(realization_claims(rc, opt.duration_scale));
    labels.push_back(fs::path(agg).filename().string());
  }
  const std::string realizations = realization_report(claims, labels);

  // 1D chains in the units of the bi-disperse aggregate (paper: u = 10 is
  // 0.05 m/s); with no case run, the paper's v0 = 5e-3 m/s, d = 7.5 m.
  Units units;
  units.l0 = 7.5;
  units.v0 = 5e-3;
  units.t0 = units.l0 / units.v0;
  for (const CaseResult& c : cases) {
    if (c.ran) {
      units = c.units;
      break;
    }
  }
  ChainStudy chain;
  std::vector<double> speeds;
  for (double u : opt.chain_speeds) {
    if (u > 0) speeds.push_back(u);
  }
  if (!speeds.empty()) {
    std::fprintf(stderr, "1D chains\n");
    chain = chain_study(units, speeds, {1e-9, 1e-7, 1e-5}, opt.chain_particles, log);
  }

  std::fprintf(stderr, "figures -> %s\n", out.string().c_str());
  FigureOptions fo;
  fo.out_dir = out.string();
  fo.time_scale = opt.duration_scale;
  fo.log = log;
  const std::vector<Figure> figs = draw_figures(cases, chain, fo);
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  write_report(opt, cases, chain, figs, realizations, wall, out.string());
  std::printf("report: %s (%zu figures, %.0f s)\n", (out / "REPORT.md").string().c_str(),
              figs.size(), wall);
}

}  // namespace rubble::reproduce
