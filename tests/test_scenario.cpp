// test_scenario.cpp — the scenario parser (scenario.cpp) accepts every key
// documented in scenarios/README.md with its stated unit, fills the stated
// defaults, resolves paths relative to the file, and every shipped scenario
// parses; [run] durations in t0 units and in seconds become the right step
// counts (plan_run). The refusals: test_scenario_refusals.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>
#include <string>
#include <vector>

#include "rubble/aggregate.hpp"
#include "rubble/error.hpp"
#include "rubble/runner.hpp"
#include "rubble/scenario.hpp"
#include "rubble/units.hpp"
#include "rubble/world.hpp"
#include "test_messages.hpp"

namespace rubble {
namespace {

namespace fs = std::filesystem;

const std::string kScenarios = RUBBLE_SOURCE_DIR "/scenarios";
const std::string kAggregate = kScenarios + "/aggregates/bidisperse_500.h5";

// --- acceptance --------------------------------------------------------------------

// Every documented key, each with a value other than its default, so that
// a key read into the wrong field or ignored shows.
const char* kEveryKey = R"([scenario]
name = "every_key"
description = "all keys"
seed = 77

[particles]
distribution = "powerlaw"
count = 321
diameters = [4.0, 8.0, 12.0]
d_min = 6.0
d_max = 14.0
exponent = 2.5
total_mass = 1.5e9
boulders = [20.0, 40.0]

[material]
youngs_modulus = 7e9
poisson_ratio = 0.25
friction = 0.6
restitution_n = 0.5
restitution_s = 0.7
shape_beta = 0.9
density = 2500

[effects]
gravity = "uniform"
gravity_method = "direct"
theta = 0.7
gravity_every = 3
uniform_g = [0.1, -9.8]
contacts = true
friction = false
rolling = false
track_failures = false
viscous_damping = 0.25

[formation]
nucleus = 6
nucleus_diameter = 8.0
annulus_inner = 40.0
initial_fill = 0.3
viscous_damping = 0.002
soft_modulus_factor = 1e-4
steps_per_collision = 40
ke_threshold = 1e-7
stable_steps = 500
network_tolerance = 0.01
max_time = 1e5
collapse_friction = 0.25
collapse_shape_beta = 0.3
relax_shape_beta = 0.05

[impact]
target = "interior"
id = 12
polar_angle_deg = -45
boulder_diameter = 40.0
point = [40.0, -40.0]
on_chain = true
diameter = 10.0
min_contacts = 4
direction = "chain"
angle_deg = 60
u_impact = 4.64

[run]
duration_t0 = 4.5e-3
dt_hertz_fraction = 0.05
threads = 2

[output]
every_steps = 25
checkpoint_every_steps = 1000
fields = ["stress"]

[analysis]
alpha = 0.05
chain_fraction = 0.6
eta_s1 = 0.4
eta_s2 = 0.2
window_t0 = 2.5e-4

[[render]]
name = "speed"
layers = ["stress0", "speed", "impact"]
taus = [2.65e-4, 1.59e-3]
movie = false
png = true
size = [1280, 720]
fps = 24
u_threshold = 0.02
stress0_range = [-50.0, -1.0]

[[render]]
layers = ["sliding", "rolling"]
png = false
)";

TEST(Scenario, EveryDocumentedKeyParsesToItsValue) {
  const Scenario sc = parse_scenario(kEveryKey, "/x/every.toml");
  EXPECT_EQ(sc.path, "/x/every.toml");
  EXPECT_EQ(sc.text, kEveryKey);  // recorded verbatim in the HDF5 file
  EXPECT_EQ(sc.name, "every_key");
  EXPECT_EQ(sc.description, "all keys");
  EXPECT_EQ(sc.seed, 77u);

  // Sizes are diameters in m (not radii), masses in kg.
  const ParticleSpec& p = sc.particles;
  EXPECT_EQ(p.aggregate, "");
  EXPECT_EQ(p.distribution, "powerlaw");
  EXPECT_EQ(p.count, 321);
  EXPECT_EQ(p.diameters, (std::vector<double>{4, 8, 12}));
  EXPECT_EQ(p.d_min, 6.0);
  EXPECT_EQ(p.d_max, 14.0);
  EXPECT_EQ(p.exponent, 2.5);
  EXPECT_EQ(p.total_mass, 1.5e9);
  EXPECT_EQ(p.boulders, (std::vector<double>{20, 40}));

  EXPECT_TRUE(sc.material_given);
  const Material& m = sc.material;
  EXPECT_EQ(m.youngs_modulus, 7e9);  // Pa
  EXPECT_EQ(m.poisson_ratio, 0.25);
  EXPECT_EQ(m.friction, 0.6);
  EXPECT_EQ(m.restitution_n, 0.5);
  EXPECT_EQ(m.restitution_s, 0.7);
  EXPECT_EQ(m.shape_beta, 0.9);
  EXPECT_EQ(m.density, 2500.0);  // kg/m^3

  const Effects& e = sc.effects;
  EXPECT_EQ(e.gravity, GravityMode::kUniform);
  EXPECT_EQ(e.gravity_method, GravityMethod::kDirect);
  EXPECT_EQ(e.tree_theta, 0.7);
  EXPECT_EQ(e.gravity_every, 3);
  EXPECT_EQ(e.uniform_gravity[0], 0.1);  // m/s^2
  EXPECT_EQ(e.uniform_gravity[1], -9.8);
  EXPECT_TRUE(e.contacts);
  EXPECT_FALSE(e.friction);
  EXPECT_FALSE(e.rolling);
  EXPECT_FALSE(e.track_failures);
  EXPECT_EQ(e.viscous_damping, 0.25);  // 1/s

  const FormationSpec& f = sc.formation;
  EXPECT_EQ(f.nucleus, 6);
  EXPECT_EQ(f.nucleus_diameter, 8.0);  // m
  EXPECT_EQ(f.annulus_inner, 40.0);    // m
  EXPECT_EQ(f.initial_fill, 0.3);
  EXPECT_EQ(f.viscous_damping, 0.002);  // 1/s
  EXPECT_EQ(f.soft_modulus_factor, 1e-4);
  EXPECT_EQ(f.steps_per_collision, 40.0);
  EXPECT_EQ(f.ke_threshold, 1e-7);
  EXPECT_EQ(f.stable_steps, 500);
  EXPECT_EQ(f.network_tolerance, 0.01);
  EXPECT_EQ(f.max_time, 1e5);  // s
  EXPECT_EQ(f.collapse_friction, 0.25);
  EXPECT_EQ(f.collapse_shape_beta, 0.3);
  EXPECT_EQ(f.relax_shape_beta, 0.05);

  // Angles stay in degrees, the point in m from the COM, u_impact in v0.
  const ImpactSpec& im = sc.impact;
  EXPECT_TRUE(im.enabled);
  EXPECT_EQ(im.target, "interior");
  EXPECT_EQ(im.id, 12);
  EXPECT_EQ(im.polar_angle_deg, -45.0);
  EXPECT_EQ(im.boulder_diameter, 40.0);
  EXPECT_EQ(im.point[0], 40.0);
  EXPECT_EQ(im.point[1], -40.0);
  EXPECT_TRUE(im.on_chain);
  EXPECT_EQ(im.diameter, 10.0);
  EXPECT_EQ(im.min_contacts, 4);
  EXPECT_EQ(im.direction, "chain");
  EXPECT_EQ(im.angle_deg, 60.0);
  EXPECT_EQ(im.u_impact, 4.64);
  EXPECT_EQ(im.speed, 0.0);

  EXPECT_EQ(sc.run.duration_t0, 4.5e-3);
  EXPECT_EQ(sc.run.duration_s, 0.0);
  EXPECT_EQ(sc.run.dt_hertz_fraction, 0.05);
  EXPECT_EQ(sc.run.dt_t0, 0.0);
  EXPECT_EQ(sc.run.dt_s, 0.0);
  EXPECT_EQ(sc.run.threads, 2);

  EXPECT_EQ(sc.output.every_steps, 25);
  EXPECT_EQ(sc.output.checkpoint_every_steps, 1000);
  EXPECT_FALSE(sc.output.contacts);
  EXPECT_TRUE(sc.output.stress);
  EXPECT_FALSE(sc.output.coordination);

  EXPECT_EQ(sc.analysis.alpha, 0.05);
  EXPECT_EQ(sc.analysis.chain_fraction, 0.6);
  EXPECT_EQ(sc.analysis.eta_s1, 0.4);
  EXPECT_EQ(sc.analysis.eta_s2, 0.2);
  EXPECT_EQ(sc.analysis.window_t0, 2.5e-4);  // t0

  ASSERT_EQ(sc.renders.size(), 2u);
  const RenderSpec& r = sc.renders[0];
  EXPECT_EQ(r.name, "speed");
  EXPECT_EQ(r.layers, (std::vector<std::string>{"stress0", "speed", "impact"}));
  EXPECT_EQ(r.taus, (std::vector<double>{2.65e-4, 1.59e-3}));
  EXPECT_FALSE(r.movie);
  EXPECT_TRUE(r.png);
  EXPECT_EQ(r.width, 1280);
  EXPECT_EQ(r.height, 720);
  EXPECT_EQ(r.fps, 24);
  EXPECT_EQ(r.u_threshold, 0.02);  // v0
  EXPECT_EQ(r.stress0_range, (std::vector<double>{-50, -1}));
  // The second render keeps the other defaults, with its own stem.
  EXPECT_EQ(sc.renders[1].layers, (std::vector<std::string>{"sliding", "rolling"}));
  EXPECT_FALSE(sc.renders[1].png);
  EXPECT_TRUE(sc.renders[1].movie);
  EXPECT_NE(sc.renders[1].name, sc.renders[0].name);
}

TEST(Scenario, RestitutionSetsBothCoefficients) {
  const Scenario sc = parse_scenario(
      "[particles]\ndistribution = \"bidisperse\"\n[material]\nrestitution = 0.8\n", "/x/e.toml");
  EXPECT_EQ(sc.material.restitution_n, 0.8);
  EXPECT_EQ(sc.material.restitution_s, 0.8);
}

TEST(Scenario, DefaultsAreTheDocumentedOnes) {
  // Only the one required table, with a distribution.
  const Scenario sc =
      parse_scenario("[particles]\ndistribution = \"bidisperse\"\n", "/some/dir/my_case.toml");
  EXPECT_EQ(sc.name, "my_case");  // the file stem
  EXPECT_EQ(sc.description, "");
  EXPECT_EQ(sc.seed, 1u);

  const ParticleSpec& p = sc.particles;
  EXPECT_EQ(p.count, 500);
  EXPECT_EQ(p.diameters, (std::vector<double>{5, 10}));
  EXPECT_EQ(p.d_min, 5.0);
  EXPECT_EQ(p.d_max, 10.0);
  EXPECT_EQ(p.exponent, 3.0);
  EXPECT_EQ(p.total_mass, 0.0);
  EXPECT_TRUE(p.boulders.empty());

  // Table 1 of the paper.
  EXPECT_FALSE(sc.material_given);
  EXPECT_EQ(sc.material.youngs_modulus, 5e9);
  EXPECT_EQ(sc.material.poisson_ratio, 0.3);
  EXPECT_EQ(sc.material.friction, 1.0);
  EXPECT_EQ(sc.material.restitution_n, 0.4);
  EXPECT_EQ(sc.material.restitution_s, 0.4);
  EXPECT_EQ(sc.material.shape_beta, 0.8);
  EXPECT_EQ(sc.material.density, 3400.0);

  const Effects& e = sc.effects;
  EXPECT_EQ(e.gravity, GravityMode::kSelf);
  EXPECT_EQ(e.gravity_method, GravityMethod::kTree);
  EXPECT_EQ(e.tree_theta, 0.5);
  EXPECT_EQ(e.gravity_every, 5);
  EXPECT_EQ(e.uniform_gravity[0], 0.0);
  EXPECT_EQ(e.uniform_gravity[1], 0.0);
  EXPECT_TRUE(e.contacts && e.friction && e.rolling && e.track_failures);
  EXPECT_EQ(e.viscous_damping, 0.0);

  // 0 means "derived" for nucleus_diameter (the largest), annulus_inner
  // (3 nucleus diameters), viscous_damping (1/t_ff) and max_time (200 t_ff).
  const FormationSpec& f = sc.formation;
  EXPECT_EQ(f.nucleus, 4);
  EXPECT_EQ(f.nucleus_diameter, 0.0);
  EXPECT_EQ(f.annulus_inner, 0.0);
  EXPECT_EQ(f.initial_fill, 0.45);
  EXPECT_EQ(f.viscous_damping, 0.0);
  EXPECT_EQ(f.soft_modulus_factor, 1e-5);
  EXPECT_EQ(f.steps_per_collision, 30.0);
  EXPECT_EQ(f.ke_threshold, 1e-6);
  EXPECT_EQ(f.stable_steps, 2000);
  EXPECT_EQ(f.network_tolerance, 1e-3);
  EXPECT_EQ(f.max_time, 0.0);
  // The collapse's contact properties default to the material's.
  EXPECT_EQ(f.collapse_friction, sc.material.friction);
  EXPECT_EQ(f.collapse_shape_beta, sc.material.shape_beta);
  EXPECT_EQ(f.relax_shape_beta, f.collapse_shape_beta);
  EXPECT_EQ(sc.impact.min_contacts, 3);

  EXPECT_FALSE(sc.impact.enabled);
  EXPECT_EQ(sc.run.duration_t0, 0.0);
  EXPECT_EQ(sc.run.duration_s, 0.0);
  EXPECT_EQ(sc.run.threads, 0);  // all cores
  EXPECT_EQ(sc.output.every_steps, 50);
  EXPECT_EQ(sc.output.checkpoint_every_steps, 0);
  EXPECT_TRUE(sc.output.contacts && sc.output.stress && sc.output.coordination);
  EXPECT_EQ(sc.analysis.alpha, 0.01);
  EXPECT_EQ(sc.analysis.chain_fraction, 0.5);
  EXPECT_EQ(sc.analysis.eta_s1, 0.5);
  EXPECT_EQ(sc.analysis.eta_s2, 0.3);
  EXPECT_EQ(sc.analysis.window_t0, 1.33e-4);
  EXPECT_TRUE(sc.renders.empty());
}

TEST(Scenario, ImpactAndRenderDefaults) {
  const Scenario sc = parse_scenario(
      "[particles]\naggregate = \"" + kAggregate + "\"\n[impact]\nu_impact = 10\n[[render]]\n",
      "/x/d.toml");
  const ImpactSpec& im = sc.impact;
  EXPECT_TRUE(im.enabled);
  EXPECT_EQ(im.target, "surface");
  EXPECT_EQ(im.polar_angle_deg, 0.0);
  EXPECT_EQ(im.point[0], 0.0);
  EXPECT_EQ(im.point[1], 0.0);
  EXPECT_FALSE(im.on_chain);
  EXPECT_EQ(im.diameter, 0.0);
  EXPECT_EQ(im.direction, "center");
  EXPECT_EQ(im.angle_deg, 0.0);
  EXPECT_EQ(im.u_impact, 10.0);
  EXPECT_EQ(im.speed, 0.0);
  ASSERT_EQ(sc.renders.size(), 1u);
  const RenderSpec& r = sc.renders[0];
  EXPECT_EQ(r.name, "frames");
  EXPECT_EQ(r.layers, (std::vector<std::string>{"stress0", "speed"}));
  EXPECT_TRUE(r.taus.empty());
  EXPECT_TRUE(r.movie);
  EXPECT_TRUE(r.png);
  EXPECT_EQ(r.width, 1920);
  EXPECT_EQ(r.height, 1080);
  EXPECT_EQ(r.fps, 30);
  EXPECT_EQ(r.u_threshold, 0.01);
  EXPECT_EQ(r.stress0_range, (std::vector<double>{-100, 0}));
  // An aggregate run generates nothing: no particle count.
  EXPECT_EQ(sc.particles.count, 0);
}

TEST(Scenario, SpeedInMetresPerSecond) {
  const Scenario sc = parse_scenario(
      "[particles]\naggregate = \"" + kAggregate + "\"\n[impact]\nspeed = 0.05\n", "/x/v.toml");
  EXPECT_EQ(sc.impact.speed, 0.05);
  EXPECT_EQ(sc.impact.u_impact, 0.0);
}

TEST(Scenario, EachDistribution) {
  // Equal-number bi-disperse 5 / 10 m (the paper's main case).
  Scenario sc = parse_scenario(
      "[particles]\ndistribution = \"bidisperse\"\ncount = 3000\ndiameters = [5.0, 10.0]\n",
      "/x/b.toml");
  EXPECT_EQ(sc.particles.distribution, "bidisperse");
  EXPECT_EQ(sc.particles.count, 3000);
  // With boulders.
  sc = parse_scenario(
      "[particles]\ndistribution = \"bidisperse\"\ncount = 3000\nboulders = [20, 40, 50]\n",
      "/x/bb.toml");
  EXPECT_EQ(sc.particles.boulders, (std::vector<double>{20, 40, 50}));
  // Power law 5-10 m by count, and 5-15 m by total mass (count unused).
  sc = parse_scenario(
      "[particles]\ndistribution = \"powerlaw\"\nd_min = 5\nd_max = 10\ncount = 2000\n",
      "/x/p.toml");
  EXPECT_EQ(sc.particles.distribution, "powerlaw");
  EXPECT_EQ(sc.particles.d_max, 10.0);
  EXPECT_EQ(sc.particles.count, 2000);
  sc = parse_scenario(
      "[particles]\ndistribution = \"powerlaw\"\nd_min = 5.0\nd_max = 15.0\nexponent = 3\n"
      "total_mass = 3.0042e9\n",
      "/x/p15.toml");
  EXPECT_EQ(sc.particles.d_min, 5.0);
  EXPECT_EQ(sc.particles.d_max, 15.0);
  EXPECT_EQ(sc.particles.exponent, 3.0);
  EXPECT_EQ(sc.particles.total_mass, 3.0042e9);
  // An integer where a number is expected is a number.
  EXPECT_EQ(parse_scenario("[particles]\ndistribution = \"powerlaw\"\nd_max = 15\n", "/x/i.toml")
                .particles.d_max,
            15.0);
}

TEST(Scenario, AggregatePathIsRelativeToTheScenarioFile) {
  const std::string expected = fs::path(kAggregate).lexically_normal().string();
  // From the scenarios folder, from a subfolder, and absolute.
  const std::string a =
      parse_scenario("[particles]\naggregate = \"aggregates/bidisperse_500.h5\"\n",
                     kScenarios + "/x.toml")
          .particles.aggregate;
  const std::string b =
      parse_scenario("[particles]\naggregate = \"../aggregates/bidisperse_500.h5\"\n",
                     kScenarios + "/paper/x.toml")
          .particles.aggregate;
  const std::string c =
      parse_scenario("[particles]\naggregate = \"" + kAggregate + "\"\n", "/elsewhere/x.toml")
          .particles.aggregate;
  EXPECT_EQ(a, expected);
  EXPECT_EQ(b, expected);
  EXPECT_EQ(c, expected);
  EXPECT_TRUE(fs::path(a).is_absolute());
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(Scenario, EveryShippedScenarioParses) {
  // load_scenario reads the file; the paper cases refer to the N = 3000
  // aggregates, which may not be formed in this checkout: those are parsed
  // with the aggregate swapped for the shipped N = 500 one, so that every
  // other table is still checked.
  int files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(kScenarios)) {
    if (entry.path().extension() != ".toml") continue;
    // Sweep files are not scenarios (tests/test_sweep.cpp reads them).
    if (entry.path().parent_path().filename() == "sweeps") continue;
    ++files;
    const std::string path = entry.path().string();
    SCOPED_TRACE(path);
    std::string text = read_file(path);
    const std::regex agg_line(R"re(aggregate = "([^"]+)")re");
    std::smatch m;
    if (std::regex_search(text, m, agg_line) &&
        !fs::exists(entry.path().parent_path() / m[1].str())) {
      text = std::regex_replace(text, agg_line, "aggregate = \"" + kAggregate + "\"");
      EXPECT_NO_THROW(parse_scenario(text, path));
    } else {
      EXPECT_NO_THROW(load_scenario(path));
    }
  }
  // quickstart, 5 aggregates, 9 paper cases.
  EXPECT_GE(files, 15);
  const Scenario q = load_scenario(kScenarios + "/quickstart.toml");
  EXPECT_EQ(q.name, "quickstart");
  EXPECT_TRUE(q.impact.enabled);
  EXPECT_EQ(q.impact.u_impact, 10.0);
}

// --- durations: t0 units or seconds -------------------------------------------------

// A 7-particle hexagonal cluster: units of its own (plan_run computes them).
World small_world() {
  WorldDef def = default_world_def();
  def.capacity = 7;
  def.dt = 1e-3;
  World w(def);
  w.add_particle({.x = 0, .y = 0, .radius = 5});
  for (int k = 0; k < 6; ++k) {
    const double a = k * std::acos(-1.0) / 3;
    w.add_particle({.x = 10 * std::cos(a), .y = 10 * std::sin(a), .radius = 5});
  }
  return w;
}

RunPlan plan_of(const std::string& run_table) {
  const Scenario sc = parse_scenario(
      "[particles]\naggregate = \"" + kAggregate + "\"\n[run]\n" + run_table, "/x/run.toml");
  return plan_run(sc, small_world(), 1);
}

TEST(Scenario, DurationInT0UnitsOrSeconds) {
  const World w = small_world();
  const StateView s = w.state();
  const Units u = compute_units(s.x, s.y, s.radius, s.mass, w.def().gravitational_constant);
  ASSERT_GT(u.t0, 0);

  // t0 units for both: the count does not depend on t0 (1e-3 / 1e-6).
  RunPlan p = plan_of("duration_t0 = 1e-3\ndt_t0 = 1e-6\n");
  EXPECT_DOUBLE_EQ(p.dt, 1e-6 * u.t0);
  EXPECT_EQ(p.total_steps, 1000);
  // Seconds for both.
  p = plan_of("duration_s = 2.0\ndt_s = 1e-3\n");
  EXPECT_EQ(p.dt, 1e-3);
  EXPECT_EQ(p.total_steps, 2000);
  // Mixed: the duration in t0 units is converted with this world's t0; a
  // count off by a factor t0 (~1e3 s here) would be far from these.
  p = plan_of("duration_t0 = 0.01\ndt_s = 1e-2\n");
  EXPECT_EQ(p.total_steps, static_cast<std::int64_t>(std::ceil(0.01 * u.t0 / 1e-2 - 1e-9)));
  p = plan_of("duration_s = 100\ndt_t0 = 1e-4\n");
  EXPECT_EQ(p.total_steps, static_cast<std::int64_t>(std::ceil(100 / (1e-4 * u.t0) - 1e-9)));
  EXPECT_NE(p.total_steps, 1000000);  // i.e. the duration was not read as t0 units

  // dt as a fraction of the lightest pair's Hertz time at one velocity unit
  // (no impact), given or the documented default 0.02.
  const double t_c = hertz_contact_time(w.def().material, 5, 5, u.v0);
  EXPECT_DOUBLE_EQ(plan_of("duration_s = 1\ndt_hertz_fraction = 0.1\n").dt, 0.1 * t_c);
  EXPECT_DOUBLE_EQ(plan_of("duration_s = 1\n").dt, 0.02 * t_c);
  EXPECT_NEAR(plan_of("duration_s = 1\n").steps_per_collision, 50, 1e-9);
}

TEST(Scenario, RunWithoutADurationIsRefused) {
  try {
    plan_of("dt_s = 1e-3\n");
    FAIL() << "accepted";
  } catch (const Error& e) {
    expect_names(e.what(), {"/x/run.toml", "[run]", "duration_t0 or duration_s"});
  }
}

}  // namespace
}  // namespace rubble
