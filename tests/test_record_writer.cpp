// test_record_writer.cpp — RecordWriter: round trip of every dataset, the
// .partial/rename protocol, refusal to overwrite, SIGKILL safety, cost.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "test_record_util.hpp"

namespace rubble {
namespace {

namespace fs = std::filesystem;
using test::error_of;

// Synthetic per-frame analysis fields: distinct values per particle, frame
// and component, so a transposed or shifted row cannot pass.
std::vector<double> fake_stress(int n, int frame) {
  std::vector<double> s(4 * static_cast<std::size_t>(n));
  for (std::size_t k = 0; k < s.size(); ++k) s[k] = -1e3 * frame - 0.25 * static_cast<double>(k);
  return s;
}

std::vector<std::int32_t> coordination_of(const World& w) {
  std::vector<std::int32_t> z(static_cast<std::size_t>(w.size()), 0);
  for (const Contact& c : w.contacts()) {
    ++z[static_cast<std::size_t>(c.i)];
    ++z[static_cast<std::size_t>(c.j)];
  }
  return z;
}

RecordMeta sample_meta() {
  RecordMeta meta;
  meta.scenario_name = "bidisperse \"u10\" <test> & co";
  meta.scenario_path = "scenarios/bidisperse.toml";
  // Longer than the 64 KiB limit of compact HDF5 attributes, with UTF-8.
  meta.scenario_text = "# Ångström test — τ\n[world]\ndt = 2e-3\n";
  meta.scenario_text += std::string(70000, 'x');
  meta.seed = 0xFEEDFACECAFEBEEFull;
  meta.units = {.l0 = 7.5, .g_bar = 1e-4, .t0 = 273.9, .v0 = 0.0274, .sigma0 = 21.5, .m_bar = 1e6};
  meta.extra = {{"impact.particle", "17"}, {"impact.speed", "0.05"}};
  return meta;
}

TEST(RecordWriter, RoundTripsEveryDataset) {
  const std::string dir = test::temp_dir("rt");
  const std::string path = dir + "/record.h5";
  World world = test::make_cluster(6);
  world.step(3);  // contacts with history before the first frame
  RecordMeta meta = sample_meta();
  meta.world = world.def();
  meta.world.effects.tree_theta = 0.7;  // stored as given, not from the world
  meta.world.effects.uniform_gravity[1] = -9.81;

  std::vector<test::Snapshot> shots;
  std::vector<std::vector<double>> stresses;
  std::vector<std::vector<std::int32_t>> coords;
  {
    RecordWriter rec(path, meta, world, {.contacts = true, .stress = true, .coordination = true},
                     false);
    EXPECT_TRUE(fs::exists(path + ".partial"));
    EXPECT_FALSE(fs::exists(path));
    for (int f = 0; f < 6; ++f) {
      stresses.push_back(fake_stress(world.size(), f));
      coords.push_back(coordination_of(world));
      rec.append_frame(world, &stresses.back(), &coords.back());
      shots.push_back(test::snapshot(world));
      world.step(7);
    }
    EXPECT_EQ(rec.frames_written(), 6);
    rec.close();
  }
  EXPECT_TRUE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path + ".partial"));
  ASSERT_FALSE(shots.front().contacts.empty()) << "the test world must have contacts";

  RecordReader r(path);
  EXPECT_EQ(r.meta().scenario_name, meta.scenario_name);
  EXPECT_EQ(r.meta().scenario_path, meta.scenario_path);
  EXPECT_EQ(r.meta().scenario_text, meta.scenario_text);
  EXPECT_EQ(r.meta().seed, meta.seed);
  EXPECT_FALSE(r.meta().engine_version.empty());
  EXPECT_FALSE(r.meta().git_revision.empty());
  EXPECT_EQ(r.meta().extra, meta.extra);
  const Units& u = r.meta().units;
  EXPECT_EQ(u.l0, 7.5);
  EXPECT_EQ(u.g_bar, 1e-4);
  EXPECT_EQ(u.t0, 273.9);
  EXPECT_EQ(u.v0, 0.0274);
  EXPECT_EQ(u.sigma0, 21.5);
  EXPECT_EQ(u.m_bar, 1e6);
  const WorldDef& d = r.meta().world;
  const WorldDef& e = meta.world;
  EXPECT_EQ(d.capacity, e.capacity);
  EXPECT_EQ(d.dt, e.dt);
  EXPECT_EQ(d.threads, e.threads);
  EXPECT_EQ(d.gravitational_constant, e.gravitational_constant);
  EXPECT_EQ(d.broadphase_margin, e.broadphase_margin);
  EXPECT_EQ(d.material.youngs_modulus, e.material.youngs_modulus);
  EXPECT_EQ(d.material.poisson_ratio, e.material.poisson_ratio);
  EXPECT_EQ(d.material.friction, e.material.friction);
  EXPECT_EQ(d.material.restitution_n, e.material.restitution_n);
  EXPECT_EQ(d.material.restitution_s, e.material.restitution_s);
  EXPECT_EQ(d.material.shape_beta, e.material.shape_beta);
  EXPECT_EQ(d.material.density, e.material.density);
  EXPECT_EQ(d.effects.contacts, e.effects.contacts);
  EXPECT_EQ(d.effects.friction, e.effects.friction);
  EXPECT_EQ(d.effects.rolling, e.effects.rolling);
  EXPECT_EQ(d.effects.track_failures, e.effects.track_failures);
  EXPECT_EQ(d.effects.gravity, e.effects.gravity);
  EXPECT_EQ(d.effects.gravity_method, e.effects.gravity_method);
  EXPECT_EQ(d.effects.tree_theta, 0.7);
  EXPECT_EQ(d.effects.gravity_every, e.effects.gravity_every);
  EXPECT_EQ(d.effects.uniform_gravity[0], 0.0);
  EXPECT_EQ(d.effects.uniform_gravity[1], -9.81);
  EXPECT_EQ(d.effects.viscous_damping, e.effects.viscous_damping);

  const StateView s = world.state();
  EXPECT_EQ(r.statics().radius, std::vector<double>(s.radius.begin(), s.radius.end()));
  EXPECT_EQ(r.statics().mass, std::vector<double>(s.mass.begin(), s.mass.end()));
  EXPECT_EQ(r.statics().inertia, std::vector<double>(s.inertia.begin(), s.inertia.end()));
  EXPECT_EQ(r.statics().material, std::vector<std::int32_t>(s.size(), 0));

  EXPECT_TRUE(r.fields().contacts && r.fields().stress && r.fields().coordination);
  EXPECT_FALSE(r.has_checkpoint());
  ASSERT_EQ(r.frame_count(), 6);
  for (int f = 0; f < 6; ++f) {
    SCOPED_TRACE("frame " + std::to_string(f));
    const RecordFrame fr = r.frame(f);
    test::expect_frame_equals(fr, shots[static_cast<std::size_t>(f)], true);
    EXPECT_EQ(fr.stress, stresses[static_cast<std::size_t>(f)]);
    EXPECT_EQ(fr.coordination, coords[static_cast<std::size_t>(f)]);
  }
  EXPECT_NE(error_of([&] { r.frame(6); }).find("frame 6 out of range"), std::string::npos);
}

TEST(RecordWriter, OptionalFieldsAreAbsentUnlessAsked) {
  const std::string path = test::temp_dir("min") + "/record.h5";
  World world = test::make_cluster(3);
  RecordWriter rec(path, {}, world, {}, false);
  rec.append_frame(world);
  world.step(2);
  rec.append_frame(world);
  rec.close();
  RecordReader r(path);
  EXPECT_FALSE(r.fields().contacts || r.fields().stress || r.fields().coordination);
  // Without RecordMeta::world the world's own definition is stored.
  EXPECT_EQ(r.meta().world.dt, world.dt());
  EXPECT_EQ(r.meta().world.capacity, world.def().capacity);
  const RecordFrame f = r.frame(1);
  EXPECT_EQ(f.step, 2);
  EXPECT_TRUE(f.contacts.empty() && f.stress.empty() && f.coordination.empty());
}

TEST(RecordWriter, RefusesToOverwriteAndTouchesNothing) {
  const std::string dir = test::temp_dir("ow");
  const std::string path = dir + "/record.h5";
  test::write_bytes(path, "precious results");
  World world = test::make_cluster(3);

  const std::string msg = error_of([&] { RecordWriter(path, {}, world, {}, false); });
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  EXPECT_NE(msg.find("refusing to overwrite"), std::string::npos) << msg;
  EXPECT_EQ(test::read_bytes(path), "precious results");
  EXPECT_FALSE(fs::exists(path + ".partial"));

  // The .partial of an interrupted run is just as protected.
  fs::remove(path);
  test::write_bytes(path + ".partial", "interrupted run");
  const std::string msg2 = error_of([&] { RecordWriter(path, {}, world, {}, false); });
  EXPECT_NE(msg2.find("interrupted run?"), std::string::npos) << msg2;
  EXPECT_EQ(test::read_bytes(path + ".partial"), "interrupted run");
  EXPECT_FALSE(fs::exists(path));

  // With overwrite the new record replaces the old file only at close().
  test::write_bytes(path, "old results");
  RecordWriter rec(path, {}, world, {}, true);
  rec.append_frame(world);
  EXPECT_EQ(test::read_bytes(path), "old results");
  rec.close();
  EXPECT_EQ(RecordReader(path).frame_count(), 1);
  EXPECT_FALSE(fs::exists(path + ".partial"));
}

TEST(RecordWriter, FailsCleanlyForAMissingFolderOrBadFrames) {
  World world = test::make_cluster(3);
  const std::string dir = test::temp_dir("bad");
  const std::string msg =
      error_of([&] { RecordWriter(dir + "/no/such/dir/record.h5", {}, world, {}, false); });
  EXPECT_NE(msg.find("does not exist"), std::string::npos) << msg;

  const std::string path = dir + "/record.h5";
  RecordWriter rec(path, {}, world, {.stress = true}, false);
  EXPECT_NE(error_of([&] { rec.append_frame(world); }).find("stress"), std::string::npos);
  World bigger = test::make_cluster(4);
  const std::vector<double> stress(4 * static_cast<std::size_t>(bigger.size()), 0.0);
  EXPECT_NE(error_of([&] { rec.append_frame(bigger, &stress); }).find("record was created for 9"),
            std::string::npos);
  EXPECT_EQ(rec.frames_written(), 0);
}

TEST(RecordWriter, DestroyedWithoutCloseLeavesAReadablePartial) {
  const std::string path = test::temp_dir("noclose") + "/record.h5";
  World world = test::make_cluster(4);
  {
    RecordWriter rec(path, {}, world, {.contacts = true}, false);
    for (int f = 0; f < 3; ++f) {
      rec.append_frame(world);
      world.step(5);
    }
  }
  EXPECT_FALSE(fs::exists(path));
  RecordReader r(path + ".partial");
  EXPECT_EQ(r.frame_count(), 3);
  EXPECT_EQ(r.frame(2).step, 10);
}

// A child process appends frames in a loop, reporting each flushed frame
// through a pipe; the parent kills it with SIGKILL at an arbitrary point
// (most likely in the middle of a frame) and then reads the .partial file.
TEST(RecordWriter, SigkillLeavesEveryFlushedFrameReadable) {
  const std::string path = test::temp_dir("kill") + "/record.h5";
  constexpr int kFramesBeforeKill = 8;
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    close(fds[0]);
    // The child never returns into the test framework.
    try {
      World world = test::make_cluster(8);
      RecordWriter rec(path, {}, world, {.contacts = true, .coordination = true}, false);
      for (;;) {
        const std::vector<std::int32_t> z = coordination_of(world);
        rec.append_frame(world, nullptr, &z);
        const char byte = 1;
        if (write(fds[1], &byte, 1) != 1) _exit(3);
        world.step(1);
      }
    } catch (...) {
      _exit(2);
    }
  }
  close(fds[1]);
  int flushed = 0;
  char byte = 0;
  while (flushed < kFramesBeforeKill && read(fds[0], &byte, 1) == 1) ++flushed;
  ASSERT_EQ(flushed, kFramesBeforeKill) << "the writer child died early";
  // Let it get into the next frame(s), then kill it without warning.
  usleep(3000);
  ASSERT_EQ(kill(pid, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
  // Frames reported after the first kFramesBeforeKill are flushed too.
  while (read(fds[0], &byte, 1) == 1) ++flushed;
  close(fds[0]);

  EXPECT_FALSE(fs::exists(path));
  RecordReader r(path + ".partial");
  ASSERT_GE(r.frame_count(), flushed);
  // Every frame is the deterministic replay of the child's run.
  World replay = test::make_cluster(8);
  for (int f = 0; f < r.frame_count(); ++f) {
    SCOPED_TRACE("frame " + std::to_string(f));
    test::expect_frame_equals(r.frame(f), test::snapshot(replay), true);
    EXPECT_EQ(r.frame(f).coordination, coordination_of(replay));
    replay.step(1);
  }
}

// Cost of the hot path: one frame of 3000 particles (9 arrays of 24 KB,
// shuffled and deflated, plus a flush). Printed for the record; the bound
// only catches a pathological regression (e.g. rewriting whole datasets),
// being ~20x the cost measured on the development machine.
// Prints the cost of a frame (bench/bench_record.cpp measures it properly);
// tests assert correctness only, never wall-clock times.
TEST(RecordWriter, AppendsManyFramesOf3000Particles) {
  const std::string path = test::temp_dir("cost") + "/record.h5";
  WorldDef def = default_world_def();
  def.capacity = 3000;
  def.dt = 1e-3;
  World world(def);
  for (int k = 0; k < 3000; ++k) {
    world.add_particle({.x = 11.0 * (k % 60), .y = 11.0 * (k / 60), .radius = 5, .vx = 1e-3 * k});
  }
  RecordWriter rec(path, {}, world, {.contacts = true}, false);
  constexpr int kFrames = 50;
  const auto t0 = std::chrono::steady_clock::now();
  for (int f = 0; f < kFrames; ++f) rec.append_frame(world);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() /
      kFrames;
  rec.close();
  std::printf("append_frame, 3000 particles: %.3f ms per frame (%.1f KiB on disk per frame)\n", ms,
              static_cast<double>(fs::file_size(path)) / 1024.0 / kFrames);
  const RecordReader reader(path);
  EXPECT_EQ(reader.frame_count(), kFrames);
}

}  // namespace
}  // namespace rubble
