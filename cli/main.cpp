// main.cpp — the `rubble` command-line tool: subcommands over the public API.
#include <cstdio>
#include <exception>

#include "commands.hpp"
#include "rubble/error.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "rubble: 2D soft-sphere DEM of self-gravitating granular aggregates (rubble-pile\n"
      "asteroids): form aggregates, strike them, analyse force chains, render movies.",
      "rubble"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "rubble " RUBBLE_VERSION);
  rubble::cli::add_run_command(app);
  rubble::cli::add_form_command(app);
  rubble::cli::add_collide_command(app);
  rubble::cli::add_render_command(app);
  rubble::cli::add_analyze_command(app);
  rubble::cli::add_bench_command(app);
  rubble::cli::add_reproduce_command(app);

  if (argc <= 1) {
    std::fputs(app.help().c_str(), stdout);
    return 0;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const rubble::Error& e) {
    std::fprintf(stderr, "rubble: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rubble: internal error: %s\n", e.what());
    return 2;
  }
  return 0;
}
