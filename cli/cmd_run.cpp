// cmd_run.cpp — `rubble run` (not yet available).
#include "commands.hpp"
#include "rubble/error.hpp"

namespace rubble::cli {

void add_run_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("run", "(not yet available)");
  cmd->callback([] { throw Error("'rubble run' is not available in this build yet"); });
}

}  // namespace rubble::cli
