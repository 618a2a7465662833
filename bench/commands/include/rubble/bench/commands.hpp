// commands.hpp — the subcommands of `rubble bench` (bench/commands/src/, one
// file each): measured performance and accuracy of the engine and the
// renderer, run inside the tool so that they time exactly what a user runs.
#pragma once

#include <CLI/CLI.hpp>

namespace rubble::bench {

void add_gravity_command(CLI::App& bench);   // gravity_command.cpp
void add_step_command(CLI::App& bench);      // step_command.cpp
void add_accuracy_command(CLI::App& bench);  // accuracy_command.cpp
void add_render_command(CLI::App& bench);    // render_command.cpp

// Every subcommand above on `bench`, in the order `rubble bench --help` lists them.
inline void add_commands(CLI::App& bench) {
  add_gravity_command(bench);
  add_step_command(bench);
  add_accuracy_command(bench);
  add_render_command(bench);
}

}  // namespace rubble::bench
