// test_fuzz_findings.cpp — the fuzzers' findings that rubble fixed
// (fuzz/README.md, "Findings"), replayed on their reproducers in
// fuzz/findings: each is refused with rubble::Error naming the input, no
// other exception, no hang (a hang would hit the test's timeout). The
// findings inside libhdf5 1.10 itself (heap reads past a buffer) are not
// replayed here: without the sanitizers they are undefined behaviour, not a
// testable outcome.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <string>

#include "rubble/error.hpp"
#include "rubble/record.hpp"
#include "rubble/scenario.hpp"

namespace rubble {
namespace {

const std::string kFindings = RUBBLE_SOURCE_DIR "/fuzz/findings/";

// Throws rubble::Error (and only that) naming `part`.
template <class F>
void expect_error(F&& f, const std::string& part) {
  try {
    f();
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

TEST(FuzzFindings, ADamagedSwmrFileIsRefusedAtOnce) {
  // Was: the SWMR-read fallback retried its checksum-failing superblock
  // 100 times with growing sleeps (27 s).
  const std::string f = kFindings + "swmr-read-retry-hang.h5";
  expect_error([&] { RecordReader r(f); }, "swmr-read-retry-hang.h5");
  expect_error([&] { (void)load_checkpoint(f, 1); }, "swmr-read-retry-hang.h5");
}

TEST(FuzzFindings, AnAggregatePathTooLongIsAScenarioError) {
  // Was: std::filesystem_error out of parse_scenario.
  std::ifstream in(kFindings + "scenario-aggregate-name-too-long.toml", std::ios::binary);
  const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  ASSERT_FALSE(text.empty());
  expect_error([&] { (void)parse_scenario(text, RUBBLE_SOURCE_DIR "/scenarios/fuzz.toml"); },
               "aggregate");
}

TEST(FuzzFindings, AFileHdf5CannotOpenIsRefused) {
  // libhdf5 leaks 56 bytes on it (inside H5Fopen); rubble must still answer
  // with its own error.
  const std::string f = kFindings + "hdf5-open-error-leak.h5";
  expect_error([&] { RecordReader r(f); }, "hdf5-open-error-leak.h5");
}

}  // namespace
}  // namespace rubble
