// cmd_render.cpp — `rubble render` (not yet available).
#include "commands.hpp"
#include "rubble/error.hpp"

namespace rubble::cli {

void add_render_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("render", "(not yet available)");
  cmd->callback([] { throw Error("'rubble render' is not available in this build yet"); });
}

}  // namespace rubble::cli
