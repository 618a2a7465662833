// cmd_collide.cpp — `rubble collide` (not yet available).
#include "commands.hpp"
#include "rubble/error.hpp"

namespace rubble::cli {

void add_collide_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("collide", "(not yet available)");
  cmd->callback([] { throw Error("'rubble collide' is not available in this build yet"); });
}

}  // namespace rubble::cli
