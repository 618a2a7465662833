// bench_gravity.cpp — `rubble bench gravity` (not yet available).
#include "bench_commands.hpp"
#include "rubble/error.hpp"

namespace rubble::cli {

void add_bench_gravity(CLI::App& bench) {
  auto* cmd = bench.add_subcommand("gravity", "(not yet available)");
  cmd->callback([] { throw Error("'rubble bench gravity' is not available yet"); });
}

}  // namespace rubble::cli
