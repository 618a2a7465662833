// cmd_reproduce.cpp — `rubble reproduce` (not yet available).
#include "commands.hpp"
#include "rubble/error.hpp"

namespace rubble::cli {

void add_reproduce_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("reproduce", "(not yet available)");
  cmd->callback([] { throw Error("'rubble reproduce' is not available in this build yet"); });
}

}  // namespace rubble::cli
