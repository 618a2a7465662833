// commands.hpp — one function per subcommand of the `rubble` tool; each
// registers its options and callback on the given app. Callbacks report
// failures by throwing rubble::Error (main prints it and exits 1).
#pragma once

#include <CLI/CLI.hpp>

namespace rubble::cli {

void add_run_command(CLI::App& app);        // cmd_run.cpp
void add_form_command(CLI::App& app);       // cmd_form.cpp
void add_collide_command(CLI::App& app);    // cmd_collide.cpp
void add_render_command(CLI::App& app);     // cmd_render.cpp
void add_analyze_command(CLI::App& app);    // cmd_analyze.cpp
void add_bench_command(CLI::App& app);      // cmd_bench.cpp
void add_reproduce_command(CLI::App& app);  // cmd_reproduce.cpp
void add_sweep_command(CLI::App& app);      // cmd_sweep.cpp
void add_export_command(CLI::App& app);     // cmd_export.cpp

// Every subcommand above, in the order `rubble --help` lists them (the
// program and the command-line fuzzer register the same set).
inline void add_all_commands(CLI::App& app) {
  add_run_command(app);
  add_form_command(app);
  add_collide_command(app);
  add_render_command(app);
  add_analyze_command(app);
  add_bench_command(app);
  add_reproduce_command(app);
  add_sweep_command(app);
  add_export_command(app);
}

}  // namespace rubble::cli
