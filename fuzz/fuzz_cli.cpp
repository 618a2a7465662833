// fuzz_cli.cpp — libFuzzer target for the `rubble` command line: the input
// is split into arguments (on NUL and newline bytes) and parsed by the real
// CLI11 app with every subcommand and option of cli/, every option's
// validator included. A parse that succeeds stops before the command's
// callback, so it does not start a simulation (see silence()). A parse either succeeds or throws
// CLI::ParseError / rubble::Error; anything else is a finding.
#include <CLI/CLI.hpp>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "commands.hpp"
#include "rubble/error.hpp"

namespace {

// A subcommand's callback owns the variables its options write into (a
// shared_ptr in the lambda): replacing it would free them under CLI11's
// feet. Instead each subcommand stops the parse once its own options are
// converted, validated and checked, before any callback runs.
void silence(CLI::App& app) {
  for (CLI::App* sub : app.get_subcommands({})) {
    sub->parse_complete_callback([] { throw CLI::Success(); });
    silence(*sub);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 4096) return 0;
  std::vector<std::string> args;
  std::string cur;
  for (std::size_t i = 0; i < size; ++i) {
    const char c = static_cast<char>(data[i]);
    if (c == '\0' || c == '\n') {
      args.push_back(cur);
      cur.clear();
    } else {
      cur.push_back(c);
    }
  }
  args.push_back(cur);
  if (args.size() > 64) return 0;
  CLI::App app{"rubble", "rubble"};
  app.require_subcommand(1);
  rubble::cli::add_all_commands(app);
  silence(app);
  // CLI11 takes the arguments in reverse order.
  std::vector<std::string> rev(args.rbegin(), args.rend());
  try {
    app.parse(rev);
  } catch (const CLI::ParseError&) {
  } catch (const rubble::Error&) {
  }
  return 0;
}
