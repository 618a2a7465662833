// fuzz_scenario.cpp — libFuzzer target for rubble::parse_scenario.
//
// Contract under test (rubble/scenario.hpp): any text either parses into a
// Scenario or throws rubble::Error. Any other exception, a crash, a
// sanitizer report or a hang is a finding. The path lies in scenarios/ so
// that `aggregate = "aggregates/bidisperse_500.h5"` resolves and the parser
// reaches the tables after [particles].
#include <cstddef>
#include <cstdint>
#include <string>

#include "rubble/error.hpp"
#include "rubble/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const rubble::Scenario sc =
        rubble::parse_scenario(text, RUBBLE_SOURCE_DIR "/scenarios/fuzz.toml");
    // A scenario that parsed must be internally consistent.
    if (sc.renders.size() > 0 && sc.renders.front().layers.empty()) __builtin_trap();
  } catch (const rubble::Error&) {
    // Refused with a message: the expected outcome for bad input.
  }
  return 0;
}
