// test_restart.cpp — `rubble run SCENARIO --from RECORD --frame K`: a new
// run from the full state a record keeps at frame K ([output]
// checkpoint_frames, or its last frame) repeats the original run's later
// frames bit for bit, in its own folder; bad sources and frames are refused
// with the reason and the key to set.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cli_util.hpp"
#include "rubble/record.hpp"

namespace rubble {
namespace {

namespace fs = std::filesystem;

const std::string kAggregate = RUBBLE_SOURCE_DIR "/scenarios/aggregates/bidisperse_500.h5";

// A short impact run on the shipped aggregate, a frame every 10 steps.
std::string scenario(const std::string& dir, const std::string& output) {
  const std::string path = dir + "/s.toml";
  std::ofstream(path) << "[particles]\naggregate = \"" << kAggregate
                      << "\"\n[impact]\ntarget = \"surface\"\nu_impact = 10\n"
                      << "[run]\nduration_t0 = 1.5e-4\nthreads = 1\n[output]\nevery_steps = 10\n"
                      << output;
  return path;
}

std::string hash_of(const Cli& r) {
  const auto at = r.output.rfind("state-hash ");
  return at == std::string::npos ? std::string() : r.output.substr(at + 11, 16);
}

// Bit for bit (a stress tensor may be NaN, docs/hdf5-schema.md).
bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

void expect_same_frame(const RecordFrame& a, const RecordFrame& b, int k) {
  EXPECT_EQ(a.step, b.step) << "frame " << k;
  EXPECT_EQ(a.time, b.time) << "frame " << k;
  EXPECT_TRUE(same_bits(a.x, b.x)) << "frame " << k;
  EXPECT_TRUE(same_bits(a.y, b.y)) << "frame " << k;
  EXPECT_TRUE(same_bits(a.vx, b.vx)) << "frame " << k;
  EXPECT_TRUE(same_bits(a.vy, b.vy)) << "frame " << k;
  EXPECT_TRUE(same_bits(a.angle, b.angle)) << "frame " << k;
  EXPECT_TRUE(same_bits(a.omega, b.omega)) << "frame " << k;
  EXPECT_TRUE(same_bits(a.fx, b.fx)) << "frame " << k;
  EXPECT_TRUE(same_bits(a.fy, b.fy)) << "frame " << k;
  EXPECT_TRUE(same_bits(a.torque, b.torque)) << "frame " << k;
  EXPECT_TRUE(same_bits(a.stress, b.stress)) << "frame " << k;
  EXPECT_EQ(a.coordination, b.coordination) << "frame " << k;
  ASSERT_EQ(a.contacts.size(), b.contacts.size()) << "frame " << k;
  for (std::size_t c = 0; c < a.contacts.size(); ++c) {
    EXPECT_EQ(a.contacts[c].i, b.contacts[c].i);
    EXPECT_EQ(a.contacts[c].j, b.contacts[c].j);
    EXPECT_EQ(a.contacts[c].fn, b.contacts[c].fn);
    EXPECT_EQ(a.contacts[c].delta_s, b.contacts[c].delta_s);
    EXPECT_EQ(a.contacts[c].delta_r, b.contacts[c].delta_r);
  }
}

void expect_refused(const Cli& r, const std::string& part) {
  EXPECT_NE(r.status, 0) << r.output;
  EXPECT_NE(r.output.find(part), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("internal error"), std::string::npos) << r.output;
}

TEST(Restart, FromAFrameRepeatsTheLaterFramesBitForBit) {
  const std::string dir = fresh_test_dir("restart", "bitwise");
  const std::string sc = scenario(dir, "checkpoint_frames = [2, 4]\n");
  const Cli a = run_cli("run " + sc + " -o " + dir + "/a --no-render --hash");
  ASSERT_EQ(a.status, 0) << a.output;
  const RecordReader ra(dir + "/a/record.h5");
  ASSERT_GE(ra.frame_count(), 6);
  const std::vector<int> kept = ra.restart_frames();
  EXPECT_EQ(kept, (std::vector<int>{2, 4, ra.frame_count() - 1}));
  // No checkpoint files are left beside the finished record.
  EXPECT_FALSE(fs::exists(dir + "/a/record.frame-2.checkpoint.h5"));

  const Cli b = run_cli("run " + sc + " --from " + dir + "/a/record.h5 --frame 2 -o " + dir +
                        "/b --no-render --hash");
  ASSERT_EQ(b.status, 0) << b.output;
  EXPECT_EQ(hash_of(b), hash_of(a));
  ASSERT_FALSE(hash_of(a).empty());
  const RecordReader rb(dir + "/b/record.h5");
  ASSERT_EQ(rb.frame_count(), ra.frame_count());
  for (int k = 0; k < ra.frame_count(); ++k) expect_same_frame(ra.frame(k), rb.frame(k), k);
  EXPECT_EQ(rb.meta().extra.at("restart.frame"), "2");
  // The new record keeps its own restart frames (4 again, as asked).
  EXPECT_EQ(rb.restart_frames(), kept);
  // And a restart of the restart from frame 4 ends on the same hash.
  const Cli c = run_cli("run " + sc + " --from " + dir + "/b/record.h5 --frame 4 -o " + dir +
                        "/c --no-render --hash");
  ASSERT_EQ(c.status, 0) << c.output;
  EXPECT_EQ(hash_of(c), hash_of(a));
}

TEST(Restart, FrameCheckpointsSurviveAnInterruptedRunAndItsResume) {
  const std::string dir = fresh_test_dir("restart", "resume");
  const std::string sc = scenario(dir, "checkpoint_frames = [1, 3]\ncheckpoint_every_steps = 20\n");
  const Cli full = run_cli("run " + sc + " -o " + dir + "/full --no-render --hash");
  ASSERT_EQ(full.status, 0) << full.output;
  ASSERT_EQ(run_cli("run " + sc + " -o " + dir + "/cut --no-render --max-steps 25").status, 0);
  // A running (or interrupted) record: its frame checkpoints are files.
  EXPECT_EQ(RecordReader(dir + "/cut/record.h5.partial").restart_frames(), (std::vector<int>{1}));
  const Cli resumed =
      run_cli("run " + sc + " --resume " + dir + "/cut/record.h5 --no-render --hash");
  ASSERT_EQ(resumed.status, 0) << resumed.output;
  EXPECT_EQ(hash_of(resumed), hash_of(full));
  const RecordReader r(dir + "/cut/record.h5");
  EXPECT_EQ(r.restart_frames(), RecordReader(dir + "/full/record.h5").restart_frames());
  const Cli b = run_cli("run " + sc + " --from " + dir + "/cut/record.h5 --frame 1 -o " + dir +
                        "/b --no-render --hash");
  ASSERT_EQ(b.status, 0) << b.output;
  EXPECT_EQ(hash_of(b), hash_of(full));
}

TEST(Restart, AResumeFromTheCheckpointAtStepZeroKeepsOneFrameZero) {
  // The kill campaign found it: a run killed after its step-0 checkpoint
  // was resumed with frame 0 appended a second time.
  const std::string dir = fresh_test_dir("restart", "step0");
  const std::string sc = scenario(dir, "checkpoint_every_steps = 25\n");
  const Cli full = run_cli("run " + sc + " -o " + dir + "/full --no-render --hash");
  ASSERT_EQ(full.status, 0) << full.output;
  ASSERT_EQ(run_cli("run " + sc + " -o " + dir + "/cut --no-render --max-steps 0").status, 0);
  const Cli resumed =
      run_cli("run " + sc + " --resume " + dir + "/cut/record.h5 --no-render --hash");
  ASSERT_EQ(resumed.status, 0) << resumed.output;
  EXPECT_EQ(hash_of(resumed), hash_of(full));
  EXPECT_EQ(RecordReader(dir + "/cut/record.h5").steps(),
            RecordReader(dir + "/full/record.h5").steps());
}

TEST(Restart, BadSourcesAndFramesAreRefused) {
  const std::string dir = fresh_test_dir("restart", "bad");
  const std::string sc = scenario(dir, "checkpoint_frames = [2]\n");
  ASSERT_EQ(run_cli("run " + sc + " -o " + dir + "/a --no-render").status, 0);
  const std::string rec = dir + "/a/record.h5";
  const std::string before = read_bytes(rec);
  const int frames = RecordReader(rec).frame_count();
  const std::string o = " -o " + dir + "/new --no-render";
  // A frame without its full state: names the key to set.
  expect_refused(run_cli("run " + sc + " --from " + rec + " --frame 1" + o),
                 "[output] checkpoint_frames = [1]");
  expect_refused(run_cli("run " + sc + " --from " + rec + " --frame " + std::to_string(frames) + o),
                 "out of range");
  expect_refused(run_cli("run " + sc + " --from " + rec + " --frame two" + o), "--frame");
  expect_refused(run_cli("run " + sc + " --from " + rec + " --frame -1" + o), "--frame");
  expect_refused(run_cli("run " + sc + " --from " + rec + o), "--frame");
  expect_refused(run_cli("run " + sc + " --frame 2" + o), "--from");
  expect_refused(run_cli("run " + sc + " --from " + dir + "/missing.h5 --frame 2" + o),
                 "no such record");
  expect_refused(run_cli("run " + sc + " --from " + rec + " --frame 2 --resume " + rec + o),
                 "--resume and --from");
  // Never into the source's folder.
  expect_refused(run_cli("run " + sc + " --from " + rec + " --frame 2 -o " + dir + "/a --force"),
                 "its own output folder");
  // Other physics.
  const std::string other = dir + "/other";
  fs::create_directories(other);
  std::ofstream(other + "/s.toml") << read_bytes(sc) << "[material]\nfriction = 0.5\n";
  expect_refused(run_cli("run " + other + "/s.toml --from " + rec + " --frame 2" + o), "material");
  // A damaged source.
  std::string bytes = before;
  for (std::size_t k = 0; k < 64; ++k) bytes[k] ^= 0x5a;
  std::ofstream(dir + "/bad.h5", std::ios::binary) << bytes;
  expect_refused(run_cli("run " + sc + " --from " + dir + "/bad.h5 --frame 2" + o), "bad.h5");
  std::ofstream(dir + "/text.h5") << "not a record\n";
  expect_refused(run_cli("run " + sc + " --from " + dir + "/text.h5 --frame 2" + o), "text.h5");
  // The source was only read; nothing was written for the refused runs.
  EXPECT_EQ(read_bytes(rec), before);
  EXPECT_FALSE(fs::exists(dir + "/new/record.h5"));
  EXPECT_FALSE(fs::exists(dir + "/new/record.h5.partial"));
  // The last frame is always restartable (the final checkpoint).
  const Cli last =
      run_cli("run " + sc + " --from " + rec + " --frame " + std::to_string(frames - 1) + o);
  EXPECT_EQ(last.status, 0) << last.output;
}

}  // namespace
}  // namespace rubble
