// test_hostile.cpp — records and inputs as a hostile user would try them
// (issue: no data loss, no crash, no hang, no silent garbage): one writer
// per folder, a failed --resume that touches nothing, names and paths that
// stay in the output folder, numbers validated where they enter, derived
// quantities checked before a run, bounded reads of a damaged record, the
// dt advisor at u_impact 1e4. Kills at random instants: crash_kill_short.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <hdf5.h>
#include <sys/file.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>
#include <string>
#include <vector>

#include "cli_util.hpp"
#include "io/h5.hpp"
#include "rubble/error.hpp"
#include "rubble/record.hpp"

namespace rubble {
namespace {

namespace fs = std::filesystem;

const std::string kAggregate = RUBBLE_SOURCE_DIR "/scenarios/aggregates/bidisperse_500.h5";

std::string temp_dir(const std::string& name) {
  return fresh_test_dir("hostile", name);
}

// A short impact run on the shipped aggregate (a few hundred ms).
std::string scenario(const std::string& dir, const std::string& extra = "",
                     const std::string& impact = "u_impact = 10") {
  const std::string path = dir + "/s.toml";
  std::ofstream(path) << "[particles]\naggregate = \"" << kAggregate
                      << "\"\n[impact]\ntarget = \"surface\"\n"
                      << impact << "\n[run]\nduration_t0 = 1.5e-4\nthreads = 1\n"
                      << extra;
  return path;
}

void expect_refused(const Cli& r, const std::string& part) {
  EXPECT_NE(r.status, 0) << r.output;
  EXPECT_NE(r.output.find(part), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("internal error"), std::string::npos) << r.output;
}

TEST(Hostile, OneWriterPerFolderForceIncluded) {
  const std::string dir = temp_dir("lock");
  const std::string sc = scenario(dir);
  ASSERT_EQ(run_cli("run " + sc + " -o " + dir + "/out --no-render").status, 0);
  const std::string before = read_bytes(dir + "/out/record.h5");
  // Another process holds the folder: a --force run must not touch it.
  const int fd = ::open((dir + "/out/.rubble.lock").c_str(), O_RDWR);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    // The child runs the CLI while the parent holds the lock.
    const Cli r = run_cli("run " + sc + " -o " + dir + "/out --force --no-render");
    _exit(r.status != 0 && r.output.find("another rubble process") != std::string::npos ? 0 : 1);
  }
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  ::close(fd);
  EXPECT_EQ(read_bytes(dir + "/out/record.h5"), before);
  // Released: the same command runs.
  EXPECT_EQ(run_cli("run " + sc + " -o " + dir + "/out --force --no-render").status, 0);
}

TEST(Hostile, AFailedResumeLeavesTheRecordByteForByte) {
  const std::string dir = temp_dir("resume");
  const std::string sc = scenario(dir, "[output]\nevery_steps = 10\ncheckpoint_every_steps = 20\n");
  const std::string rec = dir + "/out/record.h5";
  ASSERT_EQ(run_cli("run " + sc + " -o " + dir + "/out --no-render --max-steps 30").status, 0);
  const std::string partial = read_bytes(rec + ".partial");
  // Changed physics: refused, naming the keys.
  const std::string other = dir + "/other";
  fs::create_directories(other);
  const std::string changed = scenario(other, "[material]\nfriction = 0.5\n", "u_impact = 20");
  expect_refused(run_cli("run " + changed + " --resume " + rec), "impact.u_impact");
  expect_refused(run_cli("run " + changed + " --resume " + rec), "material");
  // -o naming another folder.
  expect_refused(run_cli("run " + sc + " --resume " + rec + " -o " + dir + "/elsewhere"),
                 "resumed in its own folder");
  // A damaged checkpoint.
  const std::string ckpt = dir + "/out/record.checkpoint.h5";
  std::string bytes = read_bytes(ckpt);
  for (std::size_t k = bytes.size() / 2; k < bytes.size() / 2 + 64; ++k) bytes[k] ^= 0x5a;
  std::ofstream(ckpt, std::ios::binary | std::ios::trunc) << bytes;
  EXPECT_NE(run_cli("run " + sc + " --resume " + rec + " --no-render").status, 0);
  EXPECT_EQ(read_bytes(rec + ".partial"), partial);
  EXPECT_FALSE(fs::exists(rec));
}

TEST(Hostile, ResumingACompleteRecordChangesNothing) {
  const std::string dir = temp_dir("complete");
  const std::string sc = scenario(dir);
  const std::string rec = dir + "/out/record.h5";
  const Cli first = run_cli("run " + sc + " -o " + dir + "/out --no-render --hash");
  ASSERT_EQ(first.status, 0) << first.output;
  const std::string before = read_bytes(rec);
  const Cli again = run_cli("run " + sc + " --resume " + rec + " --no-render --hash");
  ASSERT_EQ(again.status, 0) << again.output;
  EXPECT_EQ(read_bytes(rec), before);
  const std::string hash = first.output.substr(first.output.rfind("state-hash"));
  EXPECT_NE(again.output.find(hash), std::string::npos) << again.output;
}

TEST(Hostile, ANewCadenceOnResumeKeepsTheFramesUniform) {
  const std::string dir = temp_dir("cadence");
  const std::string rec = dir + "/out/record.h5";
  const std::string sc = scenario(dir, "[output]\nevery_steps = 20\ncheckpoint_every_steps = 30\n");
  ASSERT_EQ(run_cli("run " + sc + " -o " + dir + "/out --no-render --max-steps 40").status, 0);
  const std::string other = dir + "/b";
  fs::create_directories(other);
  const std::string sc7 =
      scenario(other, "[output]\nevery_steps = 7\ncheckpoint_every_steps = 30\n");
  const Cli r = run_cli("run " + sc7 + " --resume " + rec + " --no-render");
  ASSERT_EQ(r.status, 0) << r.output;
  const RecordReader reader(rec);
  const std::vector<std::int64_t> steps = reader.steps();
  ASSERT_GE(steps.size(), 4u);
  // 0, 20 before the checkpoint at 30; then 37, 44, ... and the last step.
  EXPECT_EQ(steps[0], 0);
  EXPECT_EQ(steps[1], 20);
  for (std::size_t k = 3; k + 1 < steps.size(); ++k) EXPECT_EQ(steps[k] - steps[k - 1], 7);
}

TEST(Hostile, NamesAndPathsStayInTheOutputFolder) {
  const std::string dir = temp_dir("names");
  for (const char* bad : {"../../x", "..", ".hidden", "a/b"}) {
    const std::string sc =
        scenario(dir, std::string("[[render]]\nname = \"") + bad + "\"\nlayers = [\"speed\"]\n");
    expect_refused(run_cli("run " + sc + " -o " + dir + "/out"), "[render.0] name");
  }
  std::ofstream(dir + "/dots.toml") << "[scenario]\nname = \"..\"\n[particles]\naggregate = \""
                                    << kAggregate << "\"\n[run]\nduration_t0 = 1e-4\n";
  expect_refused(run_cli("run " + dir + "/dots.toml"), "[scenario] name");
  const std::string sc = scenario(dir);
  expect_refused(run_cli("run " + sc + " -o " + dir + "/" + std::string(300, 'a')),
                 "longer than 255");
  std::string deep = dir;
  for (int k = 0; k < 1000; ++k) deep += "/abcd";
  expect_refused(run_cli("run " + sc + " -o " + deep), "characters long");
  EXPECT_FALSE(fs::exists(dir + "/out"));
}

TEST(Hostile, AnalyzeAndRenderWriteUnderOutNotBesideTheirInput) {
  // An input may sit in the repository (scenarios/aggregates/*.h5): without
  // -o the outputs go to out/<command>/<stem> of the working folder.
  const std::string dir = temp_dir("default_out");
  fs::create_directories(dir + "/inputs");
  fs::copy_file(kAggregate, dir + "/inputs/agg.h5");
  const std::string cd = "cd '" + dir + "' && '" RUBBLE_BINARY_DIR "/rubble' ";
  ASSERT_EQ(std::system((cd + "analyze inputs/agg.h5 > analyze.log 2>&1").c_str()), 0)
      << read_bytes(dir + "/analyze.log");
  EXPECT_TRUE(fs::exists(dir + "/out/analyze/agg/summary.json"));
  ASSERT_EQ(
      std::system(
          (cd + "render inputs/agg.h5 --layers stress0 --no-movie > render.log 2>&1").c_str()),
      0)
      << read_bytes(dir + "/render.log");
  EXPECT_TRUE(fs::exists(dir + "/out/render/agg"));
  std::vector<std::string> beside;
  for (const auto& e : fs::directory_iterator(dir + "/inputs")) {
    beside.push_back(e.path().filename().string());
  }
  EXPECT_EQ(beside, std::vector<std::string>{"agg.h5"});
}

TEST(Hostile, EveryFlagNumberIsValidated) {
  const std::string dir = temp_dir("flags");
  const std::string sc = scenario(dir);
  ASSERT_EQ(run_cli("run " + sc + " -o " + dir + "/out --no-render").status, 0);
  const std::string rec = dir + "/out/record.h5";
  expect_refused(run_cli("run " + sc + " --threads 100000"), "--threads");
  expect_refused(run_cli("run " + sc + " --threads=-1"), "[0, 256]");
  expect_refused(run_cli("run " + sc + " --threads 2147483647"), "--threads");
  expect_refused(run_cli("form " + sc + " -o x.h5 --threads 100000"), "--threads");
  for (const char* a : {"--alpha=-1", "--alpha=0", "--alpha=nan", "--s1=0", "--s2=5",
                        "--chain-fraction=2", "--u-impact=-5", "--histogram-bins=1000000000"}) {
    const std::string flag = std::string(a).substr(0, std::string(a).find('='));
    expect_refused(run_cli("analyze " + rec + " " + a), flag + ": =");
  }
  expect_refused(run_cli("render " + rec + " --frames 5-2"), "--frames 5-2");
  expect_refused(run_cli("render " + rec + " --frames 0-x"), "--frames");
  expect_refused(run_cli("render " + rec + " --taus nan"), "--taus");
  expect_refused(run_cli("collide --speed 1e6"), "overlap");
  expect_refused(run_cli("collide --speed nan"), "--speed");
}

TEST(Hostile, DerivedQuantitiesAreCheckedBeforeTheRun) {
  const std::string dir = temp_dir("derived");
  std::ofstream(dir + "/long.toml")
      << "[particles]\naggregate = \"" << kAggregate << "\"\n[run]\nduration_t0 = 1e300\n";
  expect_refused(run_cli("run " + dir + "/long.toml -o " + dir + "/a"), "[run] duration_t0");
  expect_refused(run_cli("run " + dir + "/long.toml --explain"), "[run] duration_t0");
  std::ofstream(dir + "/drag.toml")
      << "[particles]\naggregate = \"" << kAggregate
      << "\"\n[effects]\ncontacts = false\ngravity = \"none\"\nviscous_damping = 1e6\n"
         "[run]\nduration_s = 1\ndt_s = 1e-3\n";
  expect_refused(run_cli("run " + dir + "/drag.toml -o " + dir + "/b"), "viscous_damping");
  // No dt runs an impact beyond the contact model: refused with the reason.
  expect_refused(run_cli("run " + scenario(dir, "", "u_impact = 1e4") + " -o " + dir + "/c"),
                 "at any dt");
  expect_refused(run_cli("run " + scenario(dir, "", "u_impact = 1e5") + " -o " + dir + "/c"),
                 "at any dt");
  EXPECT_FALSE(fs::exists(dir + "/c/record.h5.partial"));
}

TEST(Hostile, MessagesInTheUsersTerms) {
  const std::string dir = temp_dir("messages");
  expect_refused(run_cli("bogus"), "unknown command 'bogus'");
  // bench --help lists only subcommands that exist (it once listed a
  // `render` that did not; `bench render` exists now).
  const Cli help = run_cli("bench --help");
  for (const char* sub : {"step", "gravity", "accuracy", "render"}) {
    if (help.output.find(std::string("  ") + sub + " ") == std::string::npos) continue;
    EXPECT_EQ(run_cli(std::string("bench ") + sub + " --help").status, 0) << sub;
  }
  expect_refused(run_cli("run " + dir), "is a folder, not a scenario file");
  std::ofstream(dir + "/p.toml") << "[particles]\naggregate = \"" << kAggregate
                                 << "\"\n[material]\npoisson_ratio = 0.49995\n"
                                    "[effects]\nviscous_damping = 1e8\n[run]\nduration_t0 = 1\n";
  expect_refused(run_cli("run " + dir + "/p.toml"),
                 "poisson_ratio: = 0.49995: must be in [0, 0.4999]");
  std::ofstream(dir + "/d.toml")
      << "[particles]\naggregate = \"" << kAggregate
      << "\"\n[effects]\nviscous_damping = 1e8\n[run]\nduration_t0 = 1\n";
  expect_refused(run_cli("run " + dir + "/d.toml"),
                 "viscous_damping: = 1e+08: must be in [0, 1e6]");
  std::ofstream(dir + "/i.toml") << "[particles]\naggregate = \"" << kAggregate
                                 << "\"\n[impact]\ntarget = \"id\"\nid = -1\nu_impact = 1\n"
                                    "[run]\nduration_t0 = 1\n";
  expect_refused(run_cli("run " + dir + "/i.toml"), "id: = -1: must be in [0,");
}

TEST(Hostile, ExplainMatchesTheRecordAndNeverForms) {
  const std::string dir = temp_dir("explain");
  const std::string sc = scenario(dir, "[output]\nevery_steps = 7\n");
  const Cli e = run_cli("run " + sc + " --explain");
  ASSERT_EQ(e.status, 0) << e.output;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(e.output, m, std::regex("\\((\\d+) frames\\)"))) << e.output;
  ASSERT_EQ(run_cli("run " + sc + " -o " + dir + "/out --no-render").status, 0);
  EXPECT_EQ(std::stoi(m[1].str()), RecordReader(dir + "/out/record.h5").frame_count());
  // A formation scenario is explained without forming (it would take minutes).
  std::ofstream(dir + "/form.toml") << "[particles]\ndistribution = \"bidisperse\"\ncount = 3000\n"
                                       "[run]\nduration_t0 = 1e-3\n";
  const Cli f = run_cli("run " + dir + "/form.toml --explain");
  EXPECT_EQ(f.status, 0) << f.output;
  EXPECT_NE(f.output.find("formed by gravitational collapse first"), std::string::npos);
  std::ofstream(dir + "/nodur.toml")
      << "[particles]\ndistribution = \"bidisperse\"\ncount = 3000\n";
  expect_refused(run_cli("run " + dir + "/nodur.toml --explain"), "give duration_t0 or duration_s");
  expect_refused(run_cli("run " + dir + "/nodur.toml -o " + dir + "/n"), "give duration_t0");
}

// A record whose header claims 1e12 radii: refused from its size, without
// allocating 8 TB (a byte-flipped record took 44 s and 17 GB before).
TEST(Hostile, ReadsAreBoundedByTheFileSize) {
  const std::string dir = temp_dir("bounded");
  const std::string path = dir + "/forged.h5";
  {
    const hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    const hid_t g = H5Gcreate2(f, "/static", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    hsize_t dims[1] = {1000000000000ULL}, chunk[1] = {1024};
    const hid_t space = H5Screate_simple(1, dims, nullptr);
    const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
    H5Pset_chunk(dcpl, 1, chunk);
    const hid_t d =
        H5Dcreate2(f, "/static/radius", H5T_IEEE_F64LE, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    H5Dclose(d);
    H5Pclose(dcpl);
    H5Sclose(space);
    H5Gclose(g);
    H5Fclose(f);
  }
  const h5::Where w{path};
  h5::Id file = h5::open_file(path, false, w);
  try {
    h5::open_dataset(file, "/static/radius", w, "test");
    ADD_FAILURE() << "a dataset larger than its file was opened";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/static/radius claims 1000000000000 values"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(RecordReader{path}, Error);
}

}  // namespace
}  // namespace rubble
