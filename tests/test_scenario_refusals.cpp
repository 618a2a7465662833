// test_scenario_refusals.cpp — the scenario parser's refusals that
// tests/test_bad_input.cpp does not already cover: inconsistent
// combinations of keys, unknown enumeration values, wrong array lengths, a
// table of the wrong kind, non-finite and out-of-range integers, a missing
// scenario file. Each message names file, table, key and reason.
#include <gtest/gtest.h>

#include <string>

#include "rubble/error.hpp"
#include "rubble/scenario.hpp"
#include "test_messages.hpp"

namespace rubble {
namespace {

const std::string kAggregate = RUBBLE_SOURCE_DIR "/scenarios/aggregates/bidisperse_500.h5";

std::string parse_error(const std::string& text, const std::string& path = "/x/s.toml") {
  try {
    parse_scenario(text, path);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

std::string on_aggregate(const std::string& extra) {
  return "[particles]\naggregate = \"" + kAggregate + "\"\n" + extra;
}

TEST(ScenarioRefusal, MissingParticlesTable) {
  expect_names(parse_error("[run]\nduration_s = 1\n"), {"/x/s.toml", "missing table [particles]"});
}

TEST(ScenarioRefusal, ExactlyOneSourceOfParticles) {
  const std::string both =
      "[particles]\naggregate = \"" + kAggregate + "\"\ndistribution = \"bidisperse\"\n";
  expect_names(parse_error(both), {"/x/s.toml:", "[particles] aggregate", "exactly one"});
  expect_names(parse_error("[particles]\ncount = 100\n"),
               {"[particles] distribution", "exactly one"});
}

TEST(ScenarioRefusal, InconsistentParticleKeys) {
  expect_names(parse_error("[particles]\ndistribution = \"powerlaw\"\nd_min = 10\nd_max = 5\n"),
               {"/x/s.toml:4", "[particles] d_max", "must be >= d_min"});
  expect_names(parse_error("[particles]\ndistribution = \"bidisperse\"\ncount = 6\n"),
               {"/x/s.toml:3", "[particles] count", "at least 8"});
  expect_names(parse_error("[particles]\ndistribution = \"bidisperse\"\nboulders = [20, 0]\n"),
               {"[particles] boulders", "> 0"});
  expect_names(parse_error("[particles]\ndistribution = \"gaussian\"\n"),
               {"/x/s.toml:2", "[particles] distribution", "must be one of", "\"powerlaw\""});
}

TEST(ScenarioRefusal, RestitutionGivenTwice) {
  expect_names(parse_error(on_aggregate("[material]\nrestitution = 0.5\nrestitution_n = 0.4\n")),
               {"/x/s.toml:4", "[material] restitution", "not both"});
}

TEST(ScenarioRefusal, UniformFieldWithoutUniformGravity) {
  expect_names(parse_error(on_aggregate("[effects]\nuniform_g = [0, -1]\n")),
               {"/x/s.toml:4", "[effects] uniform_g", "gravity = \"uniform\""});
  EXPECT_EQ(parse_error(on_aggregate("[effects]\ngravity = \"uniform\"\nuniform_g = [0, -1]\n")),
            "");
}

TEST(ScenarioRefusal, ImpactKeysThatDoNotFitTogether) {
  // Neither or both magnitudes.
  expect_names(parse_error(on_aggregate("[impact]\ntarget = \"surface\"\n")),
               {"[impact] u_impact", "exactly one of u_impact (v0 units) or speed (m/s)"});
  expect_names(parse_error(on_aggregate("[impact]\nu_impact = 1\nspeed = 0.05\n")),
               {"[impact] u_impact", "exactly one"});
  expect_names(parse_error(on_aggregate("[impact]\nspeed = -0.05\n")),
               {"[impact] speed", "must be > 0"});
  // A target that needs its key.
  expect_names(parse_error(on_aggregate("[impact]\ntarget = \"id\"\nu_impact = 1\n")),
               {"[impact] id", "required with target = \"id\""});
  expect_names(parse_error(on_aggregate("[impact]\ntarget = \"boulder\"\nu_impact = 1\n")),
               {"[impact] boulder_diameter", "required with target = \"boulder\""});
  // Two size filters at once, and a negative mass.
  expect_names(
      parse_error(on_aggregate("[impact]\ndiameter = 10\nmass_over_mean = 3.84\nu_impact = 1\n")),
      {"[impact] mass_over_mean", "give diameter or mass_over_mean, not both"});
  expect_names(parse_error(on_aggregate("[impact]\nmass_over_mean = -1\nu_impact = 1\n")),
               {"[impact] mass_over_mean", ">= 0 (mean particle masses)"});
  // Unknown enumeration values.
  expect_names(parse_error(on_aggregate("[impact]\ntarget = \"edge\"\nu_impact = 1\n")),
               {"/x/s.toml:4", "[impact] target", "= \"edge\"", "must be one of"});
  expect_names(parse_error(on_aggregate("[impact]\ndirection = \"up\"\nu_impact = 1\n")),
               {"[impact] direction", "must be one of \"center\", \"angle\", \"chain\""});
  expect_names(parse_error(on_aggregate("[impact]\nangle_deg = 400\nu_impact = 1\n")),
               {"[impact] angle_deg", "in [-360, 360]"});
}

TEST(ScenarioRefusal, FormationDragGivenTwice) {
  const std::string both = "[formation]\nviscous_damping = 1e-4\nviscous_damping_t_ff = 0.3\n";
  expect_names(parse_error(on_aggregate(both)), {"[formation] viscous_damping_t_ff", "not both"});
  expect_names(parse_error(on_aggregate("[formation]\nviscous_damping_t_ff = 0\n")),
               {"[formation] viscous_damping_t_ff", "in [1e-3, 1e3] (1/t_ff)"});
}

TEST(ScenarioRefusal, RunKeysThatDoNotFitTogether) {
  expect_names(parse_error(on_aggregate("[run]\nduration_t0 = 1e-3\nduration_s = 1\n")),
               {"/x/s.toml:4", "[run] duration_t0", "not both"});
  expect_names(parse_error(on_aggregate("[run]\nduration_s = 1\ndt_t0 = 1e-6\ndt_s = 1e-3\n")),
               {"[run] dt_t0", "at most one of dt_t0, dt_s, dt_hertz_fraction"});
  expect_names(parse_error(on_aggregate("[run]\nduration_s = 0\n")),
               {"[run] duration_s", "must be > 0"});
}

TEST(ScenarioRefusal, UnknownLayerOrField) {
  expect_names(parse_error(on_aggregate("[[render]]\nlayers = [\"stress0\", \"glow\"]\n")),
               {"/x/s.toml:4", "[render.0] layers", "unknown layer \"glow\""});
  expect_names(parse_error(on_aggregate("[[render]]\nlayers = []\n")),
               {"[render.0] layers", "at least one layer"});
  expect_names(parse_error(on_aggregate("[output]\nfields = [\"stress\", \"heat\"]\n")),
               {"[output] fields", "unknown field \"heat\""});
  // The second [[render]] table is named by its index.
  expect_names(parse_error(on_aggregate("[[render]]\n[[render]]\nfps = 0\n")),
               {"/x/s.toml:5", "[render.1] fps", "must be in [1, 240]"});
}

TEST(ScenarioRefusal, WrongArrayLengths) {
  expect_names(parse_error(on_aggregate("[[render]]\nsize = [1280]\n")),
               {"[render.0] size", "must have 2 entries"});
  expect_names(parse_error(on_aggregate("[impact]\npoint = [1, 2, 3]\nu_impact = 1\n")),
               {"[impact] point", "must have 2 entries"});
  expect_names(parse_error("[particles]\ndistribution = \"bidisperse\"\ndiameters = []\n"),
               {"[particles] diameters", "1 to 8 entries"});
  expect_names(parse_error(on_aggregate("[[render]]\nsize = [8, 8]\n")),
               {"[render.0] size", "[16, 8192]"});
}

TEST(ScenarioRefusal, TablesOfTheWrongKind) {
  expect_names(parse_error("particles = 3\n"), {"/x/s.toml:1", "[particles] must be a table"});
  expect_names(parse_error(on_aggregate("[render]\nname = \"x\"\n")),
               {"/x/s.toml:3", "[[render]] must be an array of tables"});
  expect_names(parse_error(on_aggregate("[impact]\nu_impact = [1]\n")),
               {"[impact] u_impact", "must be a number, not an array"});
}

TEST(ScenarioRefusal, NonFiniteAndOutOfRangeIntegers) {
  expect_names(parse_error(on_aggregate("[material]\ndensity = inf\n")),
               {"/x/s.toml:4", "[material] density", "finite"});
  expect_names(parse_error(on_aggregate("[material]\nfriction = nan\n")),
               {"[material] friction", "finite"});
  expect_names(parse_error(on_aggregate("[scenario]\nseed = -1\n")),
               {"[scenario] seed", "= -1", "must be in [0, 2147483647]"});
  expect_names(parse_error(on_aggregate("[formation]\nnucleus = 65\n")),
               {"[formation] nucleus", "must be in [0, 64]"});
  expect_names(parse_error(on_aggregate("[formation]\ncollapse_friction = -0.1\n")),
               {"[formation] collapse_friction", "in [0, 1000]"});
  expect_names(parse_error(on_aggregate("[formation]\ncollapse_shape_beta = 11\n")),
               {"[formation] collapse_shape_beta", "in [0, 10]"});
  expect_names(parse_error(on_aggregate("[formation]\nrelax_shape_beta = -1\n")),
               {"[formation] relax_shape_beta", "in [0, 10]"});
  expect_names(parse_error(on_aggregate("[impact]\nu_impact = 1\nmin_contacts = -1\n")),
               {"[impact] min_contacts", "must be in [0, 64]"});
  expect_names(parse_error(on_aggregate("[scenario]\nname = \"a/b\"\n")),
               {"[scenario] name", "letters, digits, '_', '-' or '.'"});
}

TEST(ScenarioRefusal, MissingScenarioFile) {
  try {
    load_scenario("/nonexistent/dir/absent.toml");
    FAIL() << "accepted";
  } catch (const Error& e) {
    expect_names(e.what(), {"/nonexistent/dir/absent.toml", "no such file"});
  }
}

}  // namespace
}  // namespace rubble
