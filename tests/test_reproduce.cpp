// test_reproduce.cpp — `rubble reproduce` pieces: the scenario rewriting of
// quick runs, the 1D-chain law, and a smoke run of one short paper case on
// the shipped N = 500 aggregate through analysis and figures.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "cli_util.hpp"
#include "rubble/console/progress.hpp"
#include "rubble/record.hpp"
#include "rubble/reproduce/reproduce.hpp"
#include "rubble/scenario.hpp"

namespace fs = std::filesystem;
using namespace rubble::reproduce;

namespace {

const char* kScenario = R"([scenario]
name = "x"

[particles]
aggregate = "../aggregates/bidisperse_3000.h5"

[run]
duration_t0 = 6.3e-3

[[render]]
name = "r"
layers = ["stress0"]

[output]
every_steps = 25
)";

}  // namespace

TEST(Progress, FirstReportClaimsNoRate) {
  // `rubble run` creates its display at the runner's first report, after a
  // first run of up to 100 steps (or later, when it resumes a run): a rate
  // counted from the display's creation claimed millions of steps a second
  // and an ETA of 0 s. The rate counts from the first report instead.
  testing::internal::CaptureStderr();
  {
    rubble::console::Progress p("run", 5336);
    p.update(50, 0.087);
  }
  const std::string line = testing::internal::GetCapturedStderr();
  EXPECT_NE(line.find("run: step 50/5336"), std::string::npos) << line;
  EXPECT_NE(line.find("? steps/s"), std::string::npos) << line;
  EXPECT_NE(line.find("ETA ?"), std::string::npos) << line;
}

TEST(Progress, FramesAreCountedAsFramesWithAnEta) {
  // A renderer's display showed "step 12  t = 0 s  7 steps/s 12/108" and no
  // ETA: frames are not steps and have no simulated time. Its last line
  // ("render: 108 frames in ...") ran on after the display's on a terminal.
  testing::internal::CaptureStderr();
  {
    rubble::console::Progress p("render speed", 0, rubble::console::ProgressUnit::kFrames);
    p.set_total(108);
    p.update(1, 0);
    p.finish("render speed: 108 frames in 7.3 s");
  }
  const std::string out = testing::internal::GetCapturedStderr();
  EXPECT_NE(out.find("render speed: frame 1/108 ( 0.9%)  ? frames/s  ETA ?"), std::string::npos)
      << out;
  EXPECT_EQ(out.find("t = "), std::string::npos) << out;
  EXPECT_EQ(out.find("steps"), std::string::npos) << out;
  EXPECT_NE(out.find("\nrender speed: 108 frames in 7.3 s\n"), std::string::npos) << out;
}

// The 95% interval of the claims over realizations: Student's t with K - 1
// degrees of freedom, non-finite values (claims not measured) left out.
TEST(Realizations, IntervalIsStudentT) {
  const Interval a = interval95({1, 2, 3, NAN, 4, 5});
  EXPECT_EQ(a.n, 5);
  EXPECT_DOUBLE_EQ(a.mean, 3);
  EXPECT_NEAR(a.sd, std::sqrt(2.5), 1e-15);
  const double half = 2.776 * std::sqrt(2.5) / std::sqrt(5.0);  // t(0.975, 4) = 2.776
  EXPECT_NEAR(a.lo, 3 - half, 1e-12);
  EXPECT_NEAR(a.hi, 3 + half, 1e-12);
  const Interval one = interval95({0.7});
  EXPECT_EQ(one.n, 1);
  EXPECT_DOUBLE_EQ(one.mean, 0.7);
  EXPECT_TRUE(std::isnan(one.lo));
  EXPECT_EQ(interval95({}).n, 0);
}

// The verdict column of the realizations' table: the interval against the
// paper's bound, range or value, with "unresolved" when it straddles.
TEST(Realizations, VerdictOfAnIntervalAgainstThePaper) {
  auto in = [](double lo, double hi) {
    Interval i;
    i.n = 5;
    i.lo = lo;
    i.hi = hi;
    i.mean = 0.5 * (lo + hi);
    return i;
  };
  const PaperClaim above{ClaimKind::kAbove, 0.72}, below{ClaimKind::kBelow, 0.0022},
      range{ClaimKind::kRange, 0.75, 0.79}, value{ClaimKind::kValue, 0.0073};
  EXPECT_EQ(verdict(above, in(0.73, 0.80)), "yes");
  EXPECT_EQ(verdict(above, in(0.643, 0.669)), "**no**");  // eta at u = 1000
  EXPECT_EQ(verdict(above, in(0.70, 0.75)), "unresolved");
  EXPECT_EQ(verdict(below, in(0.0016, 0.0048)), "unresolved");
  EXPECT_EQ(verdict(below, in(0.001, 0.002)), "yes");
  EXPECT_EQ(verdict(range, in(0.784, 0.788)), "yes");
  EXPECT_EQ(verdict(range, in(0.807, 0.809)), "**no**");
  EXPECT_EQ(verdict(range, in(0.78, 0.80)), "unresolved");
  EXPECT_EQ(verdict(value, in(0.0020, 0.0053)), "**no**");
  EXPECT_EQ(verdict(value, in(0.006, 0.008)), "yes");
  // No claim, or no interval (one realization): nothing to judge.
  EXPECT_EQ(verdict(PaperClaim{}, in(0, 1)), "-");
  Interval one;
  one.n = 1;
  one.mean = 0.8;
  EXPECT_EQ(verdict(above, one), "-");
}

// --realizations must be a whole number >= 1: refused before anything is
// written (the output folder is not created).
TEST(Realizations, BadCountsAreRefusedAndWriteNothing) {
  const fs::path out = fs::path(RUBBLE_BINARY_DIR) / "realizations_refused";
  fs::remove_all(out);
  for (const char* bad : {"0", "-2", "2.5", "two", "1001"}) {
    const rubble::Cli r = rubble::run_cli(std::string("reproduce --realizations ") + bad + " -o " +
                                          out.string() + " --work " + out.string());
    EXPECT_NE(r.status, 0) << bad;
    EXPECT_NE(r.output.find("--realizations"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out)) << bad;
  }
}

TEST(Reproduce, AdaptScenarioTextReplacesAggregateDropsRendersScalesDuration) {
  const std::string t = adapt_scenario_text(kScenario, "/abs/agg.h5", 0.5, 10);
  EXPECT_NE(t.find("aggregate = \"/abs/agg.h5\""), std::string::npos);
  EXPECT_EQ(t.find("bidisperse_3000"), std::string::npos);
  EXPECT_EQ(t.find("[[render]]"), std::string::npos);
  EXPECT_EQ(t.find("layers"), std::string::npos);
  EXPECT_NE(t.find("duration_t0 = 0.00315"), std::string::npos);
  EXPECT_NE(t.find("[effects]\ngravity_every = 10"), std::string::npos);
  // Tables after a [[render]] table survive.
  EXPECT_NE(t.find("every_steps = 25"), std::string::npos);
  // No change requested: only the render tables go.
  const std::string same = adapt_scenario_text(kScenario, "", 1, 1);
  EXPECT_NE(same.find("bidisperse_3000"), std::string::npos);
  EXPECT_NE(same.find("duration_t0 = 6.3e-3"), std::string::npos);
  EXPECT_EQ(same.find("[effects]"), std::string::npos);
  // A stand-in aggregate drops the impact's mass filter (its size
  // distribution need not have a particle of that mass); the scenario's own
  // aggregate keeps it.
  const std::string by_mass =
      "[particles]\naggregate = \"a.h5\"\n[impact]\nmass_over_mean = 3.84\nu_impact = 1\n";
  EXPECT_EQ(adapt_scenario_text(by_mass, "/abs/agg.h5", 1, 1).find("mass_over_mean"),
            std::string::npos);
  EXPECT_NE(adapt_scenario_text(by_mass, "", 1, 1).find("mass_over_mean = 3.84"),
            std::string::npos);
}

TEST(Reproduce, EveryPaperScenarioParsesOnTheQuickAggregate) {
  const fs::path repo = RUBBLE_SOURCE_DIR;
  const std::string agg = (repo / "scenarios/aggregates/bidisperse_500.h5").string();
  for (const CaseSpec& c : paper_cases()) {
    const fs::path p = repo / "scenarios/paper" / c.scenario;
    ASSERT_TRUE(fs::exists(p)) << p;
    std::ifstream in(p);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const rubble::Scenario sc =
        rubble::parse_scenario(adapt_scenario_text(text, agg, 1, 10), p.string());
    EXPECT_EQ(sc.particles.aggregate, agg) << c.key;
    EXPECT_TRUE(sc.renders.empty()) << c.key;
    EXPECT_EQ(sc.effects.gravity_every, 10) << c.key;
  }
}

// Uncompressed Hertzian chains carry a solitary wave whose speed grows as
// u^(1/5) (Nesterenko), so the travel time falls as u^-0.2; restitution 0.4
// damps the pulse, which shifts the slope a little. A tolerance of 0.08
// accepts that and still fails for a linear chain (slope 0) or a wrongly
// timed peak (slopes near -1 for a ballistic, contact-free flight).
TEST(Reproduce, ChainTravelTimeFollowsTheFifthRootLaw) {
  rubble::Units u;
  u.l0 = 7.5;
  u.v0 = 5e-3;
  u.t0 = u.l0 / u.v0;
  const ChainStudy s = chain_study(u, {1, 10, 100}, {1e-9, 1e-5}, 48, {});
  ASSERT_EQ(s.runs.size(), 6u);
  for (const ChainRun& r : s.runs) EXPECT_GT(r.travel_tau, 0);
  ASSERT_EQ(s.exponents.size(), 2u);
  EXPECT_NEAR(s.exponents[0], -0.2, 0.08);
  // Pre-compression makes slow strikes faster: the slope is shallower.
  EXPECT_GT(s.exponents[1], s.exponents[0]);
  // ... and the u = 1 pulse arrives sooner with the larger embedding.
  EXPECT_LT(s.runs[3].travel_tau, s.runs[0].travel_tau);
}

// One paper case, 5% of its duration, on the N = 500 aggregate: record,
// structure, propagation metrics and the figures that need only this case.
TEST(Reproduce, QuickSurfaceImpactRunsAnalysesAndDraws) {
  const fs::path work = fs::temp_directory_path() / "rubble_test_reproduce";
  fs::remove_all(work);
  CaseOptions co;
  co.quick = true;
  co.repo = RUBBLE_SOURCE_DIR;
  co.work_dir = (work / "runs").string();
  co.threads = 1;
  co.duration_scale = 0.05;
  co.gravity_every = 10;
  const CaseSpec spec{"bidisp_u10", "bidisp_u10.toml", "a, u = 10"};
  const CaseResult c = run_case(spec, co);
  ASSERT_TRUE(c.ran) << c.skipped;
  EXPECT_EQ(c.particles, 500);
  EXPECT_GE(c.metrics.size(), 4u);
  // Frame 0 is the aggregate as formed: its filling fraction is the one
  // `rubble form` measured and stored (extra.filling_fraction, "%.6f").
  const rubble::RecordReader agg(std::string(RUBBLE_SOURCE_DIR) +
                                 "/scenarios/aggregates/bidisperse_500.h5");
  EXPECT_NEAR(c.structure.filling_fraction, std::stod(agg.meta().extra.at("filling_fraction")),
              1e-6);
  // The response has left the impacted particle by the last frame.
  EXPECT_GT(c.metrics.back().moving, 1);
  EXPECT_GT(c.metrics.back().D, 0);
  EXPECT_EQ(nearest_frame(c, 1e9), static_cast<int>(c.metrics.size()) - 1);

  // Boulder cases are skipped on the quick aggregate, with the reason.
  const CaseResult b = run_case({"boulder_u021", "boulder_u021.toml", "boulder"}, co);
  EXPECT_FALSE(b.ran);
  EXPECT_NE(b.skipped.find("boulder"), std::string::npos);

  FigureOptions fo;
  fo.out_dir = (work / "media").string();
  fs::create_directories(fo.out_dir);
  fo.width = 320;
  fo.height = 180;
  fo.plot_width = 320;
  fo.plot_height = 240;
  const std::vector<Figure> figs = draw_figures({c, b}, ChainStudy{}, fo);
  ASSERT_FALSE(figs.empty());
  for (const Figure& f : figs) {
    EXPECT_TRUE(fs::exists(fs::path(fo.out_dir) / f.file)) << f.file;
    EXPECT_FALSE(f.reading.empty()) << f.file;
  }
  EXPECT_TRUE(fs::exists(fs::path(fo.out_dir) / "fig2a_pre_impact_stress.png"));
  EXPECT_TRUE(fs::exists(fs::path(fo.out_dir) / "bidisp_u10.mp4"));
  fs::remove_all(work);
}
