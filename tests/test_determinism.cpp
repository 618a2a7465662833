// test_determinism.cpp — the step's results pinned as numbers: each reference
// scenario's state hash (World::state_hash, all state bits) after a fixed run,
// for one and two threads, through single steps and step(n), a formation and
// a run resumed from a checkpoint. A change that moves code without changing
// the arithmetic keeps every value; a change of the physics or of an
// operation order changes them, and the failure prints the new value to pin
// (with the reason in the commit). The values hold for this build's flags
// (-ffp-contract=off, no -ffast-math) on x86-64.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <string>

#include "rubble/aggregate.hpp"
#include "rubble/error.hpp"
#include "rubble/record.hpp"
#include "rubble/scenario.hpp"
#include "rubble/world.hpp"
#include "test_gas.hpp"
#include "test_record_util.hpp"

namespace rubble {
namespace {

enum class Scene {
  kContacts,       // 3000-sphere gas, contacts only: the chunked contact pass
  kTreeGravity,    // the same with tree self-gravity every step
  kDirectGravity,  // 400 spheres, direct gravity every 3rd step, drag
  kUniform,        // 400 spheres under uniform gravity, no friction
  kTreeSliced,     // tree gravity every 5th step, spread over the 5 (sliced)
};

World make_scene(Scene scene, int threads) {
  WorldDef def = default_world_def();
  def.threads = threads;
  def.effects.gravity = GravityMode::kNone;
  int n = 3000;
  switch (scene) {
    case Scene::kContacts:
      def.dt = 2e-3;
      break;
    case Scene::kTreeGravity:
      def.dt = 2e-3;
      def.effects.gravity = GravityMode::kSelf;
      def.gravitational_constant = 1e-3;  // strong enough to matter in 100 steps
      break;
    case Scene::kDirectGravity:
      n = 400;
      def.dt = 5e-3;
      def.effects.gravity = GravityMode::kSelf;
      def.effects.gravity_method = GravityMethod::kDirect;
      def.effects.gravity_every = 3;
      def.effects.viscous_damping = 0.05;
      def.gravitational_constant = 2e-4;
      break;
    case Scene::kTreeSliced:
      def.dt = 2e-3;
      def.effects.gravity = GravityMode::kSelf;
      def.effects.gravity_every = 5;
      def.effects.gravity_sliced = true;
      def.gravitational_constant = 1e-3;
      break;
    case Scene::kUniform:
      n = 400;
      def.dt = 5e-3;
      def.effects.gravity = GravityMode::kUniform;
      def.effects.uniform_gravity[1] = -0.5;
      def.effects.friction = false;
      break;
  }
  def.capacity = n;
  World w(def);
  test::fill_gas(w, n, 3);
  return w;
}

std::string hex(std::uint64_t h) {
  char s[32];
  std::snprintf(s, sizeof s, "0x%016llx", static_cast<unsigned long long>(h));
  return s;
}

#define EXPECT_HASH(world, pinned) \
  EXPECT_EQ((world).state_hash(), pinned) << "new value: " << hex((world).state_hash())

// The pinned values (see the file comment). Re-pinned after the capped
// spring rule (spring + dashpot = cap, 271a736), which changed three of
// them (direct gravity, uniform gravity, the formation).
constexpr std::uint64_t kContacts100 = 0x6a228e9ebe484abaull;
constexpr std::uint64_t kTreeGravity100 = 0xa1c627b8857fb736ull;
constexpr std::uint64_t kDirectGravity200 = 0xe7221e587803ed80ull;
constexpr std::uint64_t kUniform200 = 0x42d87cebce451f4aull;
constexpr std::uint64_t kImpact = 0x5b7564c8fe16507bull;
constexpr std::uint64_t kTreeSliced100 = 0x6271f03d524aa6bdull;
constexpr std::uint64_t kFormation = 0xa747274acacafdb6ull;

TEST(Determinism, ContactsOnlyOneTwoAndThreeThreads) {
  for (int threads : {1, 2, 3}) {
    World w = make_scene(Scene::kContacts, threads);
    w.step(100);
    EXPECT_HASH(w, kContacts100) << " (" << threads << " threads)";
  }
}

TEST(Determinism, TreeGravityOneAndTwoThreads) {
  for (int threads : {1, 2}) {
    World w = make_scene(Scene::kTreeGravity, threads);
    w.step(100);
    EXPECT_HASH(w, kTreeGravity100) << " (" << threads << " threads)";
  }
}

TEST(Determinism, SlicedTreeGravityOneAndTwoThreads) {
  // Single steps and runs that start and end inside a 5-step cycle.
  for (int threads : {1, 2}) {
    World w = make_scene(Scene::kTreeSliced, threads);
    w.step(3);
    for (int k = 0; k < 4; ++k) w.step();
    w.step(93);
    EXPECT_HASH(w, kTreeSliced100) << " (" << threads << " threads)";
  }
}

TEST(Determinism, DirectGravityWithDragInSingleSteps) {
  for (int threads : {1, 2}) {
    World w = make_scene(Scene::kDirectGravity, threads);
    for (int k = 0; k < 200; ++k) w.step();
    EXPECT_HASH(w, kDirectGravity200) << " (" << threads << " threads)";
  }
}

TEST(Determinism, UniformGravityWithoutFriction) {
  for (int threads : {1, 2}) {
    World w = make_scene(Scene::kUniform, threads);
    w.step(120);
    w.step(80);
    EXPECT_HASH(w, kUniform200) << " (" << threads << " threads)";
  }
}

TEST(Determinism, AnImpactBetweenSteps) {
  // A velocity impulse between runs of step(n): the forces of the changed
  // state are evaluated before the next kick.
  for (int threads : {1, 2}) {
    World w = make_scene(Scene::kTreeGravity, threads);
    w.step(40);
    w.set_velocity(1500, 3.0, -2.0);
    w.set_angular_velocity(1500, 0.5);
    w.step(60);
    EXPECT_HASH(w, kImpact) << " (" << threads << " threads)";
  }
}

TEST(Determinism, ARunResumedFromACheckpoint) {
  // Saved half way (after the impulse), reloaded on either thread count:
  // the continuation is the uninterrupted run's bits.
  const std::string path = test::temp_dir("resume") + "/state.h5";
  World first = make_scene(Scene::kTreeGravity, 2);
  first.step(40);
  first.set_velocity(1500, 3.0, -2.0);
  first.set_angular_velocity(1500, 0.5);
  first.step(25);
  save_checkpoint(first, path);
  for (int threads : {1, 2}) {
    World second = load_checkpoint(path, threads);
    second.step(35);
    EXPECT_HASH(second, kImpact) << " (resumed on " << threads << " threads)";
  }
}

TEST(Determinism, ARunRestoredFromASnapshot) {
  // The same through WorldState: World(state) on 1 thread, restore() on 2.
  World first = make_scene(Scene::kTreeGravity, 2);
  first.step(40);
  first.set_velocity(1500, 3.0, -2.0);
  first.set_angular_velocity(1500, 0.5);
  first.step(25);
  WorldState state = first.snapshot();
  ASSERT_EQ(state.size(), 3000u);
  state.def.threads = 1;
  World second(state);
  EXPECT_EQ(second.state_hash(), first.state_hash());
  second.step(35);
  EXPECT_HASH(second, kImpact) << " (World(state), 1 thread)";
  World third = make_scene(Scene::kContacts, 2);
  third.restore(first.snapshot());
  third.step(35);
  EXPECT_HASH(third, kImpact) << " (restore(), 2 threads)";
}

TEST(Determinism, ASnapshotCarriesTheContactHistory) {
  // A dense cluster (sliding and rolling springs loaded), restored mid-run:
  // the continuation is the uninterrupted run's bits.
  World reference = test::make_cluster(7);
  reference.step(250);
  World first = test::make_cluster(7);
  first.step(101);
  const WorldState state = first.snapshot();
  ASSERT_FALSE(state.contacts.empty());
  World second(state);
  second.step(149);
  EXPECT_EQ(second.state_hash(), reference.state_hash());
}

TEST(Determinism, ABadStateIsRejectedAndLeavesTheWorldAlone) {
  World w = test::make_cluster(7);
  w.step(50);
  const std::uint64_t before = w.state_hash();
  WorldState bad = w.snapshot();
  bad.vy.pop_back();
  EXPECT_THROW(w.restore(bad), Error);
  bad = w.snapshot();
  ASSERT_GE(bad.contacts.size(), 2u);
  std::swap(bad.contacts[0], bad.contacts[1]);
  EXPECT_THROW(w.restore(bad), Error);
  bad = w.snapshot();
  bad.contacts[0].j = 1000;
  EXPECT_THROW(w.restore(bad), Error);
  bad = w.snapshot();
  bad.radius[3] = -1;
  EXPECT_THROW(w.restore(bad), Error);
  EXPECT_EQ(w.state_hash(), before);
}

TEST(Determinism, ASmallFormation) {
  // The default formation protocol on 40 particles (seed 2 settles
  // quickly, ~1 s): collapse, settling, relaxation at the true modulus and
  // the spatial renumbering. One thread: the paths of two are pinned above.
  const Scenario sc = parse_scenario(
      "[scenario]\nseed = 2\n[particles]\ndistribution = \"bidisperse\"\ncount = 40\n"
      "diameters = [5.0, 10.0]\n",
      "/x/formation.toml");
  FormationReport report;
  const World w = form_aggregate(sc, 1, report, {});
  EXPECT_HASH(w, kFormation);
}

}  // namespace
}  // namespace rubble
