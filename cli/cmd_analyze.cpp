// cmd_analyze.cpp — `rubble analyze` (not yet available).
#include "commands.hpp"
#include "rubble/error.hpp"

namespace rubble::cli {

void add_analyze_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("analyze", "(not yet available)");
  cmd->callback([] { throw Error("'rubble analyze' is not available in this build yet"); });
}

}  // namespace rubble::cli
