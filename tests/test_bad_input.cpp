// test_bad_input.cpp — bad input gets a clear error and loses nothing: each
// refusal names the file, key or particle and the reason; the CLI exits
// non-zero; existing outputs are left untouched. Through the library
// (parse_scenario, load_scenario, RecordReader, load_checkpoint,
// run_scenario) and through the `rubble` binary.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "cli_util.hpp"
#include "rubble/error.hpp"
#include "rubble/record.hpp"
#include "rubble/runner.hpp"
#include "rubble/scenario.hpp"
#include "rubble/world.hpp"
#include "test_messages.hpp"

namespace rubble {
namespace {

namespace fs = std::filesystem;

const std::string kAggregate = RUBBLE_SOURCE_DIR "/scenarios/aggregates/bidisperse_500.h5";

std::string temp_dir(const std::string& name) {
  return fresh_test_dir("bad_input", name);
}

void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

// A valid scenario on the shipped aggregate; `extra` is appended.
std::string scenario_text(const std::string& extra = "") {
  return "[particles]\naggregate = \"" + kAggregate +
         "\"\n[run]\nduration_s = 0.01\ndt_s = 0.002\n[output]\nevery_steps = 5\n" + extra;
}

std::string parse_error(const std::string& text, const std::string& path = "/x/bad.toml") {
  try {
    parse_scenario(text, path);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(BadInput, ValidScenarioParses) {
  EXPECT_NO_THROW(parse_scenario(scenario_text(), "/x/good.toml"));
}

TEST(BadInput, MalformedToml) {
  expect_names(parse_error("[particles\naggregate = 1\n"), {"/x/bad.toml:1", "malformed TOML"});
  expect_names(parse_error(scenario_text("[material]\ndensity = = 3\n")),
               {"/x/bad.toml:", "malformed TOML"});
}

TEST(BadInput, UnknownKeysAndTables) {
  expect_names(parse_error(scenario_text("[material]\ndensty = 3400\n")),
               {"/x/bad.toml:9", "[material]", "densty", "unknown key"});
  expect_names(parse_error(scenario_text("[materials]\ndensity = 3400\n")),
               {"/x/bad.toml:", "[materials]", "unknown table"});
}

TEST(BadInput, WrongTypes) {
  expect_names(parse_error(scenario_text("[material]\ndensity = \"heavy\"\n")),
               {"/x/bad.toml:9", "[material] density", "must be a number", "a string"});
  expect_names(parse_error(scenario_text("[effects]\nfriction = 1\n")),
               {"[effects] friction", "must be true or false"});
  expect_names(parse_error(scenario_text("[scenario]\nseed = 1.5\n")),
               {"[scenario] seed", "must be an integer"});
}

TEST(BadInput, OutOfRangeValues) {
  // Negative radius: sizes are diameters in scenario files.
  expect_names(parse_error("[particles]\ndistribution = \"bidisperse\"\ndiameters = [-5, 10]\n"),
               {"/x/bad.toml:3", "[particles] diameters", "must be > 0"});
  expect_names(parse_error(scenario_text("[material]\ndensity = 0\n")),
               {"/x/bad.toml:9", "[material] density", "= 0", "must be > 0"});
  for (const char* eps : {"0", "1.5", "-0.2"}) {
    expect_names(parse_error(scenario_text(std::string("[material]\nrestitution = ") + eps + "\n")),
                 {"[material] restitution", "must be in (0, 1]"});
  }
  // Restitution 1 is in range.
  EXPECT_EQ(parse_error(scenario_text("[material]\nrestitution = 1\n")), "");
}

// The library's own refusals name the particle (worlds built by code).
TEST(BadInput, BadParticlesNameTheParticle) {
  WorldDef def = default_world_def();
  def.capacity = 3;
  def.dt = 1e-3;
  World w(def);
  w.add_particle({.x = 0, .y = 0, .radius = 1});
  try {
    w.add_particle({.x = 5, .y = 0, .radius = -2});
    FAIL() << "negative radius accepted";
  } catch (const Error& e) {
    expect_names(e.what(), {"add_particle 1", "radius", "must be > 0"});
  }
  // Coincident particles: refused at the first step, naming both.
  w.add_particle({.x = 0, .y = 0, .radius = 1});
  try {
    w.step();
    FAIL() << "coincident particles accepted";
  } catch (const Error& e) {
    expect_names(e.what(), {"particles 0 and 1", "coincident"});
  }
  Material m;
  m.density = 0;
  EXPECT_THROW(validate(m), Error);
}

TEST(BadInput, MissingAndTruncatedHdf5) {
  const std::string dir = temp_dir("hdf5");
  // Missing.
  try {
    RecordReader r(dir + "/none.h5");
    FAIL();
  } catch (const Error& e) {
    expect_names(e.what(), {"none.h5", "no such file"});
  }
  expect_names(parse_error("[particles]\naggregate = \"none.h5\"\n", dir + "/s.toml"),
               {"s.toml", "[particles] aggregate", "file not found"});
  // Truncated copies of the shipped aggregate, at several lengths.
  const std::string bytes = read_bytes(kAggregate);
  ASSERT_GT(bytes.size(), 10000u);
  for (std::size_t len : {std::size_t{0}, std::size_t{100}, bytes.size() / 3, bytes.size() - 1}) {
    const std::string cut = dir + "/cut_" + std::to_string(len) + ".h5";
    write_bytes(cut, bytes.substr(0, len));
    try {
      load_checkpoint(cut, 1);
      ADD_FAILURE() << "truncated to " << len << " bytes accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(cut), std::string::npos) << e.what();
    }
  }
  // A scenario on a truncated aggregate refuses through run_scenario too.
  write_bytes(dir + "/agg.h5", bytes.substr(0, bytes.size() / 2));
  const Scenario sc = parse_scenario(
      "[particles]\naggregate = \"agg.h5\"\n[run]\nduration_s = 0.01\ndt_s = 0.002\n",
      dir + "/s.toml");
  RunOptions opt;
  opt.out_dir = dir + "/out";
  try {
    run_scenario(sc, opt);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("agg.h5"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir + "/out/record.h5"));
}

TEST(BadInput, ExistingRecordIsNotReplaced) {
  const std::string dir = temp_dir("existing");
  const std::string rec = dir + "/record.h5";
  write_bytes(rec, "precious");
  const Scenario sc = parse_scenario(scenario_text(), dir + "/s.toml");
  RunOptions opt;
  opt.out_dir = dir;
  try {
    run_scenario(sc, opt);
    FAIL();
  } catch (const Error& e) {
    expect_names(e.what(), {"record.h5", "exists"});
  }
  EXPECT_EQ(read_bytes(rec), "precious");
}

TEST(BadInput, UnwritableOutputFolder) {
  // A folder below a regular file cannot be created, even by root (who
  // ignores permission bits, so chmod would not test anything).
  const std::string dir = temp_dir("unwritable");
  write_bytes(dir + "/file", "x");
  const Scenario sc = parse_scenario(scenario_text(), dir + "/s.toml");
  RunOptions opt;
  opt.out_dir = dir + "/file/out";
  try {
    run_scenario(sc, opt);
    FAIL();
  } catch (const Error& e) {
    expect_names(e.what(), {"file/out", "cannot create output folder"});
  }
  EXPECT_EQ(read_bytes(dir + "/file"), "x");
}

// --- through the CLI -------------------------------------------------------------

TEST(BadInputCli, EachRefusalExitsNonZeroWithAMessage) {
  const std::string dir = temp_dir("cli");
  struct Case {
    const char* name;
    std::string text;
    std::initializer_list<const char*> parts;
  };
  const Case cases[] = {
      {"malformed", "[particles\n", {"malformed TOML"}},
      {"unknown_key", scenario_text("[material]\ndensty = 1\n"), {"densty", "unknown key"}},
      {"wrong_type", scenario_text("[material]\ndensity = \"x\"\n"), {"density", "a number"}},
      {"zero_density", scenario_text("[material]\ndensity = 0\n"), {"density", "must be > 0"}},
      {"restitution", scenario_text("[material]\nrestitution = 1.5\n"), {"restitution", "(0, 1]"}},
      {"missing_h5", "[particles]\naggregate = \"nope.h5\"\n", {"nope.h5", "file not found"}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string path = dir + "/" + c.name + ".toml";
    write_bytes(path, c.text);
    const std::string out = dir + "/out_" + c.name;
    fs::create_directories(out);
    write_bytes(out + "/record.h5", "keep");
    const Cli r = run_cli("run " + path + " --force --no-render -o " + out);
    EXPECT_NE(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("rubble: error: "), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(path), std::string::npos) << r.output;
    for (const char* p : c.parts) EXPECT_NE(r.output.find(p), std::string::npos) << r.output;
    // Refused before anything was written, even with --force.
    EXPECT_EQ(read_bytes(out + "/record.h5"), "keep");
  }
  // A missing scenario file and an existing record without --force.
  const Cli missing = run_cli("run " + dir + "/absent.toml");
  EXPECT_NE(missing.status, 0);
  EXPECT_NE(missing.output.find("absent.toml"), std::string::npos) << missing.output;
  const std::string good = dir + "/good.toml";
  write_bytes(good, scenario_text());
  fs::create_directories(dir + "/kept");
  write_bytes(dir + "/kept/record.h5", "keep");
  const Cli exists = run_cli("run " + good + " --no-render -o " + dir + "/kept");
  EXPECT_NE(exists.status, 0);
  EXPECT_NE(exists.output.find("exists"), std::string::npos) << exists.output;
  EXPECT_EQ(read_bytes(dir + "/kept/record.h5"), "keep");
  // An unwritable output folder.
  write_bytes(dir + "/plain", "x");
  const Cli unwritable = run_cli("run " + good + " --no-render -o " + dir + "/plain/out");
  EXPECT_NE(unwritable.status, 0);
  EXPECT_NE(unwritable.output.find("cannot create output folder"), std::string::npos)
      << unwritable.output;
}

}  // namespace
}  // namespace rubble
