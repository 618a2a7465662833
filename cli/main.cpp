// main.cpp — the `rubble` command-line tool: subcommands over the public API.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>
#include <string_view>

#include "commands.hpp"
#include "rubble/console/progress.hpp"
#include "rubble/error.hpp"

namespace {

// OpenMP's default wait policy spins idle threads for a long time between
// parallel regions; on a machine whose cores are shared (other jobs) that
// made two threads 5-45x slower than one. Measured for N = 3000 with two
// threads: a short spin (GOMP_SPINCOUNT = 10000) gave 0.73 ms per full step
// on the idle machine (1.10 ms with one thread), passive waiting 1.13 ms;
// with two busy jobs beside it 5.4 vs 3.8 ms (one thread: 2.2 ms). The
// settings are read once, when the runtime loads, before main(): so unless
// the user chose one, re-run this same program with the short spin (results
// do not depend on it). On a shared machine, prefer --threads 1.
// Commands that never step a world skip the re-run: it loads every shared
// library twice, which was half of a one-frame render's start-up.
void prefer_short_openmp_spinning(int argc, char** argv) {
  if (std::getenv("OMP_WAIT_POLICY") != nullptr || std::getenv("GOMP_SPINCOUNT") != nullptr) {
    return;
  }
  const std::string_view command = argc > 1 ? argv[1] : "";
  if (command.empty() || command == "render" || command == "--version" || command == "--help" ||
      command == "-h") {
    return;
  }
  if (setenv("GOMP_SPINCOUNT", "10000", 0) != 0) return;
  execv("/proc/self/exe", argv);
  // execv returns only on failure: carry on with the default policy.
}

}  // namespace

int main(int argc, char** argv) {
  prefer_short_openmp_spinning(argc, argv);
  CLI::App app{
      "rubble: 2D soft-sphere DEM of self-gravitating granular aggregates (rubble-pile\n"
      "asteroids): form aggregates, strike them, analyse force chains, render movies.",
      "rubble"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "rubble " RUBBLE_VERSION);
  rubble::cli::add_all_commands(app);

  if (argc <= 1) {
    std::fputs(app.help().c_str(), stdout);
    return 0;
  }
  // CLI11 would answer "A subcommand is required" to a misspelt command.
  const auto known = [&app](const std::string& name) {
    try {
      return app.get_subcommand(name) != nullptr;
    } catch (const CLI::OptionNotFound&) {
      return false;
    }
  };
  if (argv[1][0] != '-' && !known(argv[1])) {
    std::string names;
    for (const CLI::App* c : app.get_subcommands({})) {
      names += (names.empty() ? "" : ", ") + c->get_name();
    }
    std::fprintf(stderr, "rubble: error: unknown command '%s' (commands: %s; rubble --help)\n",
                 argv[1], names.c_str());
    return 1;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const rubble::Error& e) {
    // After a progress line that stays on screen: the step it stopped at.
    if (rubble::console::Progress::line_open()) std::fputc('\n', stderr);
    std::fprintf(stderr, "rubble: error: %s\n", e.what());
    return 1;
  } catch (const std::filesystem::filesystem_error& e) {
    // A path the system refuses (too long, not a folder, no permission).
    if (rubble::console::Progress::line_open()) std::fputc('\n', stderr);
    std::fprintf(stderr, "rubble: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    if (rubble::console::Progress::line_open()) std::fputc('\n', stderr);
    std::fprintf(stderr, "rubble: internal error: %s\n", e.what());
    return 2;
  }
  return 0;
}
