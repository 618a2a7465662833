// cmd_bench.cpp — `rubble bench ...`: measured performance and accuracy;
// the subcommands live with the benchmarks (bench/commands/).
#include "commands.hpp"
#include "rubble/bench/commands.hpp"

namespace rubble::cli {

void add_bench_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("bench", "Benchmarks: gravity, step, accuracy");
  cmd->require_subcommand(1);
  bench::add_commands(*cmd);
}

}  // namespace rubble::cli
