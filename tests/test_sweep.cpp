// test_sweep.cpp — scenario overrides (--set) and sweep files: parsing,
// canonical values, deterministic expansion with stable ids, shared
// formations, bad input, and the ensemble statistics.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>

#include <unistd.h>

#include "rubble/error.hpp"
#include "rubble/overrides.hpp"
#include "rubble/record_analysis.hpp"
#include "rubble/scenario.hpp"
#include "rubble/sweep.hpp"

namespace rubble {
namespace {

namespace fs = std::filesystem;

const std::string kQuickstart = std::string(RUBBLE_SOURCE_DIR) + "/scenarios/quickstart.toml";

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Overrides, SetKeysAreValidatedAsInTheFile) {
  const Scenario sc =
      load_scenario(kQuickstart, {"impact.u_impact=100", "run.duration_t0=1e-3",
                                  "impact.target=surface", "render.0.size=[640, 360]"});
  EXPECT_EQ(sc.impact.u_impact, 100);
  EXPECT_EQ(sc.run.duration_t0, 1e-3);
  EXPECT_EQ(sc.impact.target, "surface");
  ASSERT_EQ(sc.renders.size(), 1u);
  EXPECT_EQ(sc.renders[0].width, 640);
  EXPECT_EQ(sc.overrides.size(), 4u);
  // A table the file lacks is created.
  EXPECT_EQ(load_scenario(kQuickstart, {"material.friction=0.5"}).material.friction, 0.5);

  const std::string range = error_of([] { load_scenario(kQuickstart, {"impact.u_impact=-1"}); });
  EXPECT_NE(range.find("[impact] u_impact: must be > 0 (from --set impact.u_impact=-1)"),
            std::string::npos)
      << range;
  const std::string type = error_of([] { load_scenario(kQuickstart, {"impact.u_impact=fast"}); });
  EXPECT_NE(type.find("u_impact: must be a number, not a string"), std::string::npos) << type;
  const std::string unknown = error_of([] { load_scenario(kQuickstart, {"impact.speeed=1"}); });
  EXPECT_NE(unknown.find("[impact] speeed: unknown key"), std::string::npos) << unknown;
  const std::string table = error_of([] { load_scenario(kQuickstart, {"impacts.u=1"}); });
  EXPECT_NE(table.find("[impacts]: unknown table"), std::string::npos) << table;
  EXPECT_EQ(table.find(":0:"), std::string::npos) << table;
  EXPECT_NE(error_of([] { parse_override("u_impact=1"); }).find("name the table too"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_override("impact.u_impact"); }).find("expected table.key=value"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_override("impact..x=1"); }).find("not a key path"),
            std::string::npos);
}

TEST(Overrides, CanonicalValues) {
  EXPECT_EQ(canonical_value("10"), "10");
  EXPECT_EQ(canonical_value("1e1"), "10.0");
  EXPECT_EQ(canonical_value("0.10"), "0.1");
  EXPECT_EQ(canonical_value("5e-4"), "5.0e-04");
  EXPECT_EQ(canonical_value("surface"), "\"surface\"");
  EXPECT_EQ(canonical_value("\"surface\""), "\"surface\"");
  EXPECT_EQ(canonical_value("[1,2.5]"), "[1, 2.5]");
  EXPECT_EQ(canonical_value("true"), "true");
}

struct SweepDir {
  fs::path dir = fs::temp_directory_path() / ("rubble_test_sweep_" + std::to_string(::getpid()));
  SweepDir() { fs::create_directories(dir); }
  ~SweepDir() { fs::remove_all(dir); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(dir / name) << text;
    return (dir / name).string();
  }
};

std::string sweep_text(const std::string& axes, const std::string& extra = "") {
  return "[sweep]\nscenario = \"" + kQuickstart + "\"\nmetrics = [\"D_final\"]\n" + extra +
         "\n[set]\n\"run.duration_t0\" = 2e-4\n" + axes;
}

TEST(Sweep, ExpandsTheCartesianProductWithStableIds) {
  SweepDir d;
  const Sweep a = load_sweep(d.write("a.toml", sweep_text(R"(
[[axis]]
key = "impact.u_impact"
values = [1, 10, 100]
[[axis]]
key = "impact.polar_angle_deg"
range = {from = 0, to = 270, step = 90}
)")));
  ASSERT_EQ(a.cases.size(), 12u);
  EXPECT_EQ(a.cases[0].axis_overrides[0], "impact.u_impact=1");
  EXPECT_EQ(a.cases[1].axis_overrides[1], "impact.polar_angle_deg=90");
  EXPECT_EQ(a.cases[4].axis_overrides[0], "impact.u_impact=10");
  EXPECT_TRUE(a.formations.empty());
  EXPECT_EQ(a.fixed, std::vector<std::string>{"run.duration_t0=2.0e-04"});
  // The same cases in another axis order and with more values keep their ids.
  const Sweep b = load_sweep(d.write("b.toml", sweep_text(R"(
[[axis]]
key = "impact.polar_angle_deg"
values = [0, 90, 180, 270, 45]
[[axis]]
key = "impact.u_impact"
range = {from = 1, to = 1000, count = 4, log = true}
)")));
  EXPECT_EQ(b.axes[1].values, (std::vector<std::string>{"1.0", "10.0", "100.0", "1000.0"}));
  // 1 and 1.0 are different TOML values, hence other ids; with integers in
  // both files the ids agree.
  const Sweep c = load_sweep(d.write("c.toml", sweep_text(R"(
[[axis]]
key = "impact.polar_angle_deg"
values = [0, 90, 180, 270, 45]
[[axis]]
key = "impact.u_impact"
values = [1, 10, 100]
)")));
  for (const SweepCase& x : a.cases) {
    bool found = false;
    for (const SweepCase& y : c.cases) {
      if (y.id != x.id) continue;
      found = true;
      EXPECT_EQ(std::set<std::string>(x.axis_overrides.begin(), x.axis_overrides.end()),
                std::set<std::string>(y.axis_overrides.begin(), y.axis_overrides.end()));
    }
    EXPECT_TRUE(found) << x.id;
  }
  EXPECT_NE(a.fingerprint, c.fingerprint);
  EXPECT_EQ(load_sweep((d.dir / "a.toml").string()).fingerprint, a.fingerprint);
}

TEST(Sweep, FormsOneAggregatePerDistinctFormation) {
  SweepDir d;
  const std::string base = d.write("form.toml", R"(
[particles]
distribution = "bidisperse"
count = 40
[impact]
target = "surface"
u_impact = 10
[run]
duration_t0 = 1e-4
)");
  const Sweep s = load_sweep(d.write("s.toml", "[sweep]\nscenario = \"" + base + R"("
metrics = ["D_final", "eta_min"]
[[axis]]
key = "scenario.seed"
values = [1, 2, 3]
[[axis]]
key = "impact.u_impact"
values = [1, 10]
)"));
  ASSERT_EQ(s.cases.size(), 6u);
  ASSERT_EQ(s.formations.size(), 3u);  // one per seed, shared by its two speeds
  for (const SweepFormation& f : s.formations) EXPECT_EQ(f.cases.size(), 2u);
  EXPECT_EQ(s.cases[0].formation, s.cases[1].formation);
  EXPECT_NE(s.cases[0].formation, s.cases[2].formation);
  EXPECT_TRUE(s.axes[0].ensemble);
  EXPECT_FALSE(s.axes[1].ensemble);
}

TEST(Sweep, BadInputIsRefusedNamingFileKeyAndReason) {
  SweepDir d;
  auto err = [&](const std::string& text) {
    return error_of([&] { load_sweep(d.write("bad.toml", text)); });
  };
  const std::string unknown =
      err(sweep_text("[[axis]]\nkey = \"impact.u_impactt\"\nvalues = [1]\n"));
  EXPECT_NE(unknown.find("case 0 (impact.u_impactt=1): "), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("[impact] u_impactt: unknown key"), std::string::npos) << unknown;
  const std::string empty = err(sweep_text("[[axis]]\nkey = \"impact.u_impact\"\nvalues = []\n"));
  EXPECT_NE(empty.find("bad.toml:"), std::string::npos) << empty;
  EXPECT_NE(empty.find("impact.u_impact: empty axis"), std::string::npos) << empty;
  const std::string type =
      err(sweep_text("[[axis]]\nkey = \"impact.u_impact\"\nvalues = [1, \"x\"]\n"));
  EXPECT_NE(type.find("case 1 (impact.u_impact=\"x\")"), std::string::npos) << type;
  EXPECT_NE(type.find("must be a number, not a string"), std::string::npos) << type;
  const std::string metric =
      err("[sweep]\nscenario = \"" + kQuickstart + "\"\nmetrics = [\"D_last\"]\n");
  EXPECT_NE(metric.find("\"D_last\" is not a numeric key of `rubble analyze --json`"),
            std::string::npos)
      << metric;
  EXPECT_NE(
      err("[sweep]\nscenario = \"nope.toml\"\nmetrics = [\"D_final\"]\n").find("file not found"),
      std::string::npos);
  EXPECT_NE(err(sweep_text("[[axis]]\nkey = \"impact.u_impact\"\nvalues = [1, 1]\n"))
                .find("appears twice"),
            std::string::npos);
  EXPECT_NE(err(sweep_text("[[axis]]\nkey = \"run.duration_t0\"\nvalues = [1e-4]\n"))
                .find("also set in [set]"),
            std::string::npos);
  EXPECT_NE(err(sweep_text("[[axis]]\nkey = \"impact.u_impact\"\nrange = {from = 1, to = 3}\n"))
                .find("exactly one of step or count"),
            std::string::npos);
  EXPECT_NE(err(sweep_text("", "jobs = 3")).find("[sweep] jobs: unknown key"), std::string::npos);
}

TEST(Sweep, StudentTIntervals) {
  // Reference quantiles t_{0.975, df} (any statistics table).
  EXPECT_NEAR(student_t_quantile(0.975, 1), 12.7062, 1e-4);
  EXPECT_NEAR(student_t_quantile(0.975, 4), 2.7764, 1e-4);
  EXPECT_NEAR(student_t_quantile(0.975, 30), 2.0423, 1e-4);
  EXPECT_NEAR(student_t_quantile(0.025, 4), -2.7764, 1e-4);
  const EnsembleStats s = ensemble_stats({1, 2, 3, 4, 5, std::nan("")});
  EXPECT_EQ(s.n, 5);
  EXPECT_DOUBLE_EQ(s.mean, 3);
  EXPECT_NEAR(s.sd, std::sqrt(2.5), 1e-12);
  EXPECT_NEAR(s.ci_hi - s.mean, 2.7764451 * std::sqrt(2.5) / std::sqrt(5.0), 1e-6);
  EXPECT_TRUE(std::isnan(ensemble_stats({7}).sd));
  EXPECT_EQ(ensemble_stats({}).n, 0);
}

TEST(Sweep, MetricKeysAreThoseOfAnalyze) {
  // Every key the sweep accepts is a number `rubble analyze --json` prints
  // (analysis_json of a summary with propagation).
  AnalysisSummary s;
  s.has_propagation = true;
  const std::string json = analysis_json(s);
  ASSERT_FALSE(analyze_metric_keys().empty());
  for (const std::string& k : analyze_metric_keys()) {
    EXPECT_NE(json.find("\"" + k + "\": "), std::string::npos) << k << " in " << json;
  }
  EXPECT_NE(json.find("\"impact_source\": \"\""), std::string::npos) << json;
}

}  // namespace
}  // namespace rubble
