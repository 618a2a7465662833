// cmd_form.cpp — `rubble form` (not yet available).
#include "commands.hpp"
#include "rubble/error.hpp"

namespace rubble::cli {

void add_form_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("form", "(not yet available)");
  cmd->callback([] { throw Error("'rubble form' is not available in this build yet"); });
}

}  // namespace rubble::cli
