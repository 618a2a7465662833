// test_writers.cpp — one writer per output folder for every command that
// writes (run, form, render, export, analyze), and renders that replace
// existing PNGs and movies only with --force.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "cli_util.hpp"
#include "rubble/record.hpp"

namespace rubble {
namespace {

namespace fs = std::filesystem;

const std::string kAggregate = RUBBLE_SOURCE_DIR "/scenarios/aggregates/bidisperse_500.h5";

std::string run_scenario_file(const std::string& dir) {
  const std::string path = dir + "/s.toml";
  std::ofstream(path) << "[particles]\naggregate = \"" << kAggregate
                      << "\"\n[impact]\ntarget = \"surface\"\nu_impact = 10\n"
                      << "[run]\nduration_t0 = 1.5e-4\nthreads = 1\n[output]\nevery_steps = 40\n";
  return path;
}

void expect_refused(const Cli& r, const std::string& part) {
  EXPECT_NE(r.status, 0) << r.output;
  EXPECT_NE(r.output.find(part), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("internal error"), std::string::npos) << r.output;
}

// Whether another process holds DIR/.rubble.lock right now.
bool held(const std::string& dir) {
  const int fd = ::open((dir + "/.rubble.lock").c_str(), O_RDWR);
  if (fd < 0) return false;
  const bool busy = ::flock(fd, LOCK_EX | LOCK_NB) != 0 && errno == EWOULDBLOCK;
  ::close(fd);
  return busy;
}

TEST(Writers, ASecondWriterIsRefusedWhileAFormationWrites) {
  const std::string dir = fresh_test_dir("writers", "form");
  const std::string out = dir + "/agg";
  fs::create_directories(out);
  // A formation of 60 particles: seconds of work, the lock held throughout.
  std::ofstream(dir + "/form.toml")
      << "[scenario]\nseed = 2\n[particles]\ndistribution = \"bidisperse\"\ncount = 60\n"
         "diameters = [5.0, 10.0]\n";
  const std::string rec = dir + "/rec";
  fs::create_directories(rec);
  ASSERT_EQ(run_cli("run " + run_scenario_file(dir) + " -o " + rec + " --no-render").status, 0);

  const std::string first = std::string(RUBBLE_BINARY_DIR "/rubble form ") + dir +
                            "/form.toml --threads 1 -o " + out + "/a.h5 > " + dir +
                            "/first.log 2>&1";
  FILE* p = ::popen(first.c_str(), "r");
  ASSERT_NE(p, nullptr);
  bool seen = false;
  for (int k = 0; k < 30000 && !seen; ++k) {
    seen = held(out);
    if (!seen) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_TRUE(seen) << "the formation never held " << out << "/.rubble.lock";
  const std::string busy = "another rubble process is writing this folder";
  expect_refused(run_cli("form " + dir + "/form.toml -o " + out + "/b.h5"), busy);
  expect_refused(run_cli("form --renumber " + kAggregate + " -o " + out + "/a.h5 --force"), busy);
  expect_refused(run_cli("run " + run_scenario_file(dir) + " -o " + out + " --no-render"), busy);
  expect_refused(run_cli("render " + rec + "/record.h5 --out " + out + " --frames 0 --no-movie"),
                 busy);
  expect_refused(run_cli("export " + rec + "/record.h5 --format xyz -o " + out + "/a.xyz --force"),
                 busy);
  expect_refused(run_cli("analyze " + rec + "/record.h5 -o " + out), busy);
  const int status = ::pclose(p);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << read_bytes(dir + "/first.log");
  // The first writer's output is whole; the refused ones left nothing.
  EXPECT_NO_THROW(load_checkpoint(out + "/a.h5", 1));
  EXPECT_EQ(RecordReader(out + "/a.h5").frame_count(), 1);
  for (const char* f : {"b.h5", "a.xyz", "record.h5", "record.h5.partial", "frames_0000.png"}) {
    EXPECT_FALSE(fs::exists(out + "/" + f)) << f;
  }
  // Released: the folder takes a writer again.
  EXPECT_EQ(run_cli("export " + rec + "/record.h5 --format xyz -o " + out + "/a.xyz").status, 0);
}

TEST(Writers, RenderReplacesPngsAndMoviesOnlyWithForce) {
  const std::string dir = fresh_test_dir("writers", "render");
  ASSERT_EQ(run_cli("run " + run_scenario_file(dir) + " -o " + dir + " --no-render").status, 0);
  const std::string rec = dir + "/record.h5";
  const std::string png = dir + "/img/frames_0001.png";
  const std::string args = "render " + rec + " --out " + dir + "/img --size 64x48 --frames 0,1";
  const Cli made = run_cli(args + " --no-movie");
  ASSERT_EQ(made.status, 0) << made.output;
  ASSERT_TRUE(fs::exists(png));
  // A foreign file of the same name: not touched without --force.
  std::ofstream(png, std::ios::trunc) << "mine";
  const auto mtime = fs::last_write_time(dir + "/img/frames_0000.png");
  expect_refused(run_cli(args + " --no-movie"), "frames_0000.png: exists (and 1 more");
  expect_refused(run_cli(args + " --no-movie"), "--force");
  EXPECT_EQ(read_bytes(png), "mine");
  EXPECT_EQ(fs::last_write_time(dir + "/img/frames_0000.png"), mtime);
  // Other names and frames are free.
  EXPECT_EQ(run_cli(args + " --no-movie --name other").status, 0);
  EXPECT_EQ(
      run_cli("render " + rec + " --out " + dir + "/img --size 64x48 --frames 2 --no-movie").status,
      0);
  const Cli forced = run_cli(args + " --no-movie --force");
  ASSERT_EQ(forced.status, 0) << forced.output;
  EXPECT_NE(read_bytes(png), "mine");
  // The movie likewise.
  ASSERT_EQ(run_cli(args + " --no-png --name movie").status, 0);
  const std::string mp4 = read_bytes(dir + "/img/movie.mp4");
  ASSERT_FALSE(mp4.empty());
  expect_refused(run_cli(args + " --no-png --name movie"), "movie.mp4: exists;");
  EXPECT_EQ(read_bytes(dir + "/img/movie.mp4"), mp4);
  EXPECT_EQ(run_cli(args + " --no-png --name movie --force").status, 0);
}

// `bench step --latency-trace`: one CSV row per single step, the gravity
// phase cycling with the step count, written whole under its final name.
TEST(Writers, BenchStepLatencyTraceHasOneRowPerSingleStep) {
  const std::string dir = fresh_test_dir("Writers", "LatencyTrace");
  const Cli res = run_cli(
      "bench step --source synthetic --n 200 --threads 1 --steps 50 --warmup 10 "
      "--latency-steps 40 --gravity-every 5 --gravity-sliced --json --latency-trace " +
      dir + "/trace");
  ASSERT_EQ(res.status, 0) << res.output;
  std::ifstream in(dir + "/trace.200x1.csv");
  ASSERT_TRUE(in) << res.output;
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "step,phase,wall_ms,cpu_ms");
  int rows = 0, previous_phase = -1;
  while (std::getline(in, line)) {
    int step = -1, phase = -1;
    double wall = -1, cpu = -1;
    ASSERT_EQ(std::sscanf(line.c_str(), "%d,%d,%lf,%lf", &step, &phase, &wall, &cpu), 4) << line;
    EXPECT_EQ(step, rows);
    if (previous_phase >= 0) {
      EXPECT_EQ(phase, (previous_phase + 1) % 5) << line;
    }
    EXPECT_GT(wall, 0);
    EXPECT_GE(cpu, 0);
    previous_phase = phase;
    ++rows;
  }
  EXPECT_EQ(rows, 40);
  EXPECT_FALSE(std::filesystem::exists(dir + "/trace.200x1.csv.partial"));
}

}  // namespace
}  // namespace rubble
