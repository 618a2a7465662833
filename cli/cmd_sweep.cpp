// cmd_sweep.cpp — `rubble sweep SWEEP.toml -o DIR [--jobs J] [--force]`:
// ensembles and parameter sweeps (scenarios/README.md "Sweep files"), on
// local worker processes or, under `mpirun -n K`, over K ranks.
#include <toml++/toml.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>

#include "commands.hpp"
#include "rubble/error.hpp"
#include "rubble/folder_lock.hpp"
#include "sweep.hpp"

namespace rubble::cli {

namespace {

namespace fs = std::filesystem;

struct Options {
  std::string sweep, out;
  int jobs = 1, threads = 0, task = -1;
  bool force = false, list = false, no_plots = false, quiet = false;
};

void write_text(const fs::path& p, const std::string& text) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f << text;
  if (!f) throw Error(p.string() + ": cannot write");
}

// Whether the folder holds anything besides its lock file.
bool holds_files(const fs::path& dir) {
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    if (e.path().filename() != ".rubble.lock") return true;
  }
  return false;
}

// The output folder: new, this sweep's (resumed), or refused. Returns its
// lock (held until exit: one coordinator per folder), taken before
// anything in it is looked at or removed.
FolderLock prepare_folder(const Sweep& sw, const fs::path& dir, bool force) {
  const fs::path manifest = dir / "manifest.toml";
  std::error_code ec;
  if (fs::exists(dir) && !fs::is_directory(dir)) throw Error(dir.string() + ": not a folder");
  fs::create_directories(dir, ec);
  if (ec) throw Error(dir.string() + ": cannot create output folder: " + ec.message());
  FolderLock lock(dir.string());
  const bool used = holds_files(dir);
  if (used && fs::exists(manifest)) {
    std::string theirs;
    try {
      theirs = toml::parse_file(manifest.string())["fingerprint"].value_or(std::string());
    } catch (const toml::parse_error&) {
    }
    if (theirs != sw.fingerprint) {
      if (!force) {
        throw Error(dir.string() + ": holds the output of another sweep (fingerprint " + theirs +
                    ", this one " + sw.fingerprint + "); pass --force to replace it");
      }
      // Only what a sweep writes is removed.
      for (const char* p : {"cases", "aggregates", "plots"}) fs::remove_all(dir / p, ec);
      for (const char* p : {"summary.csv", "summary.h5", "stats.csv", "timings.csv",
                            "manifest.toml", "sweep.toml"}) {
        fs::remove(dir / p, ec);
      }
    }
  } else if (used && !force) {
    throw Error(dir.string() +
                ": exists and is not a sweep's output folder; pass --force to write into it");
  }
  fs::create_directories(dir / "cases", ec);
  if (ec) throw Error(dir.string() + ": cannot create output folder: " + ec.message());
  write_text(dir / "sweep.toml", sw.text);
  write_text(manifest, "name = \"" + sw.name + "\"\nfingerprint = \"" + sw.fingerprint +
                           "\"\ncases = " + std::to_string(sw.cases.size()) +
                           "\nformations = " + std::to_string(sw.formations.size()) + "\n");
  return lock;
}

void list_cases(const Sweep& sw) {
  std::printf("sweep %s: %zu cases, %zu formation(s), metrics:", sw.name.c_str(), sw.cases.size(),
              sw.formations.size());
  for (const auto& m : sw.metrics) std::printf(" %s", m.c_str());
  std::printf("\nbase scenario %s\n", sw.scenario.c_str());
  for (const auto& f : sw.fixed) std::printf("  set %s\n", f.c_str());
  for (const SweepFormation& f : sw.formations) {
    std::printf("formation %s: %zu case(s)\n", f.id.c_str(), f.cases.size());
  }
  for (const SweepCase& c : sw.cases) {
    std::printf("%5d %s%s%s", c.index, c.id.c_str(), c.formation.empty() ? "" : " on ",
                c.formation.c_str());
    for (const auto& o : c.axis_overrides) std::printf("  %s", o.c_str());
    std::printf("\n");
  }
}

void run_sweep(const Options& opt) {
  // A worker process: one task, its result file, nothing else.
  if (opt.task >= 0) {
    const Sweep sw = load_sweep(opt.sweep, false);
    if (opt.task >= sweep::task_count(sw))
      throw Error("--task " + std::to_string(opt.task) + ": no such task");
    const int rc =
        sweep::run_task(sw, opt.out, opt.task, opt.threads > 0 ? opt.threads : sw.threads);
    if (rc != 0) throw CLI::RuntimeError(rc);
    return;
  }
  sweep::mpi_init(nullptr, nullptr);
  struct Finalize {
    ~Finalize() { sweep::mpi_finalize(); }
  } finalize;
  const bool root = sweep::mpi_rank() == 0;
  std::string error;
  Sweep sw;
  fs::path dir;
  std::optional<FolderLock> lock;
  try {
    sw = load_sweep(opt.sweep);
    dir = fs::absolute(opt.out.empty() ? fs::path("out") / sw.name : fs::path(opt.out));
    if (opt.jobs < 1 || opt.jobs > 256)
      throw Error("--jobs " + std::to_string(opt.jobs) + ": must be in [1, 256]");
    if (opt.threads < 0 || opt.threads > 256) throw Error("--threads: must be in [0, 256]");
    if (opt.list) {
      if (root) list_cases(sw);
      return;
    }
    if (root) lock.emplace(prepare_folder(sw, dir, opt.force));
  } catch (const Error& e) {
    error = e.what();
  }
  // Every rank learns whether rank 0 found the folder usable.
  error = sweep::mpi_broadcast_error(root ? error : std::string());
  if (!error.empty()) {
    if (root) throw Error(error);
    throw CLI::RuntimeError(1);
  }
  sweep::ScheduleOptions so;
  so.dir = dir.string();
  so.jobs = opt.jobs;
  so.threads = opt.threads > 0 ? opt.threads : sw.threads;
  so.sweep_path = fs::absolute(opt.sweep).string();
  so.quiet = opt.quiet;
  if (!root) {
    sweep::worker_loop(sw, so);
    return;
  }
  const std::vector<sweep::TaskResult> results = sweep::run_all(sw, so);
  const int failed = sweep::write_summary(sw, so.dir, results, !opt.no_plots);
  lock.reset();
  std::printf("summary: %s\n", (dir / "summary.csv").c_str());
  std::printf("         %s\n", (dir / "summary.h5").c_str());
  std::printf("stats:   %s\n", (dir / "stats.csv").c_str());
  if (failed > 0) {
    std::printf("%d of %zu cases failed (their errors are in the summary)\n", failed,
                sw.cases.size());
    throw CLI::RuntimeError(std::min(failed, 125));
  }
}

}  // namespace

void add_sweep_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "sweep", "Run an ensemble or parameter sweep (scenarios/README.md, \"Sweep files\")");
  auto opt = std::make_shared<Options>();
  cmd->add_option("sweep", opt->sweep, "Sweep file (.toml)")->required();
  cmd->add_option("-o,--output", opt->out, "Output folder (default: out/<sweep name>)");
  cmd->add_option("--jobs", opt->jobs, "Local worker processes (per MPI rank)")
      ->capture_default_str();
  cmd->add_option("--threads", opt->threads, "Threads per case (default: the sweep's, 1)");
  cmd->add_flag("--force", opt->force, "Replace the output of another sweep");
  cmd->add_flag("--list", opt->list, "Print the cases and their ids, run nothing");
  cmd->add_flag("--no-plots", opt->no_plots, "Skip the PNG plots");
  cmd->add_flag("--quiet", opt->quiet, "No progress lines");
  cmd->add_option("--task", opt->task, "Run one task of the sweep (used by the sweep itself)")
      ->group("");
  cmd->callback([opt] { run_sweep(*opt); });
}

}  // namespace rubble::cli
