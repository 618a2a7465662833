// test_world.cpp — the world against exact expectations: conservation,
// determinism (threads, broadphase margin, step counts), the broadphase's
// near list, allocations, and the reports of bad input and failing steps.
// The contact law's analytic checks are in test_contact.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <new>
#include <numbers>
#include <string>
#include <vector>

#include "broadphase.hpp"
#include "contact_kernel.hpp"
#include "rubble/binary_collision.hpp"
#include "rubble/error.hpp"
#include "rubble/world.hpp"
#include "test_gas.hpp"
#include "test_record_util.hpp"

// Counting allocator: every operator new in this test binary is counted, so
// a test can assert that step() allocates nothing once warmed up.
static std::atomic<long> g_allocations{0};
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
#pragma GCC diagnostic pop

namespace rubble {
namespace {

using test::free_def;

TEST(World, MomentumIsConservedExactlyByContacts) {
  WorldDef def = free_def(400, 5e-3);
  World w(def);
  test::fill_gas(w, 400, 7);
  std::size_t most_contacts = 0;
  for (int k = 0; k < 2000; ++k) {
    w.step();
    most_contacts = std::max(most_contacts, w.contacts().size());
    const auto s = w.state();
    double sfx = 0, sfy = 0, mag = 0;
    for (std::size_t i = 0; i < s.size(); ++i) {
      sfx += s.fx[i];
      sfy += s.fy[i];
      mag += std::hypot(s.fx[i], s.fy[i]);
    }
    // Pairwise equal and opposite forces cancel to rounding.
    if (mag > 0) {
      EXPECT_LT(std::hypot(sfx, sfy) / mag, 1e-12);
    }
  }
  EXPECT_GT(most_contacts, 10u);
}

TEST(World, BitwiseIdenticalForOneAndTwoThreads) {
  std::uint64_t hashes[2];
  for (int t = 1; t <= 2; ++t) {
    WorldDef def = free_def(3000, 2e-3);
    def.threads = t;
    def.effects.gravity = GravityMode::kSelf;
    def.gravitational_constant = 1e-3;  // strong enough to matter in 100 steps
    World w(def);
    test::fill_gas(w, 3000, 3);
    w.step(100);
    hashes[t - 1] = w.state_hash();
  }
  EXPECT_EQ(hashes[0], hashes[1]);
}

TEST(World, BitwiseIdenticalForAnyBroadphaseMargin) {
  // The margin (and the near list's skin, 0.4 margins) only decides which
  // pairs that do not touch are also tested: the forces are the same bits.
  // 0.05 m: the near list is rebuilt every few steps; 2 m: rarely.
  std::vector<std::uint64_t> hashes;
  for (double margin : {0.05, 0.25, 2.0}) {
    WorldDef def = free_def(400, 5e-3);
    def.broadphase_margin = margin;
    World w(def);
    test::fill_gas(w, 400, 5);
    w.step(600);
    if (margin < 0.1) {
      ASSERT_GT(w.counters().proxy_moves, 400);  // the wide list changed
    }
    hashes.push_back(w.state_hash());
  }
  EXPECT_EQ(hashes[0], hashes[1]);
  EXPECT_EQ(hashes[1], hashes[2]);
}

TEST(Broadphase, NearListHoldsEveryTouchingPairAsParticlesMove) {
  // Disks that fly through one another (no forces: the worst case for a
  // pair list), updated as World::step does: escaped() while moving, then
  // update_escaped(). After every update each touching pair must be listed
  // (brute force), the list must be sorted, within the wide list, and its
  // index must match it.
  constexpr int kN = 300;
  std::vector<double> x(kN), y(kN), r(kN), vx(kN), vy(kN);
  std::uint64_t s = 99;
  auto next = [&s] {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(s >> 11) * 0x1.0p-53;
  };
  for (int k = 0; k < kN; ++k) {
    r[k] = (k % 2) ? 2.5 : 5.0;
    x[k] = 10.2 * (k % 17) + next();
    y[k] = 10.2 * (k / 17) + next();
    vx[k] = 0.06 * (next() - 0.5);
    vy[k] = 0.06 * (next() - 0.5);
  }
  Broadphase bp;
  bp.reserve(kN);
  bp.set_margin(0.25);
  bp.update(x.data(), y.data(), r.data(), kN);
  int rebuilds = 0, touching_seen = 0;
  std::vector<std::int32_t> escaped;
  for (int step = 0; step < 400; ++step) {
    escaped.clear();
    for (int k = 0; k < kN; ++k) {
      x[k] += vx[k];
      y[k] += vy[k];
      if (bp.escaped(k, x[k], y[k])) escaped.push_back(k);
    }
    const std::uint64_t before = bp.version();
    bp.update_escaped(x.data(), y.data(), r.data(), kN, escaped);
    rebuilds += bp.version() != before ? 1 : 0;
    const auto pairs = bp.pairs();
    const auto wide = bp.wide_pairs();
    auto less = [](const Broadphase::Pair& a, const Broadphase::Pair& b) {
      return a.i != b.i ? a.i < b.i : a.j < b.j;
    };
    ASSERT_TRUE(std::is_sorted(pairs.begin(), pairs.end(), less));
    for (const auto& c : pairs) {
      ASSERT_TRUE(std::binary_search(wide.begin(), wide.end(), c, less)) << c.i << " " << c.j;
    }
    for (int i = 0; i < kN; ++i) {
      for (int j = i + 1; j < kN; ++j) {
        const double dx = x[j] - x[i], dy = y[j] - y[i], sr = r[i] + r[j];
        if (dx * dx + dy * dy >= sr * sr) continue;
        ++touching_seen;
        ASSERT_TRUE(std::binary_search(pairs.begin(), pairs.end(), Broadphase::Pair{i, j}, less))
            << "step " << step << ": touching pair (" << i << ", " << j << ") not listed";
      }
    }
    const std::int32_t* fi = bp.first_of_i();
    const std::int32_t* fj = bp.first_of_j();
    const std::int32_t* by_j = bp.pairs_by_j();
    ASSERT_EQ(fi[kN], static_cast<std::int32_t>(pairs.size()));
    ASSERT_EQ(fj[kN], static_cast<std::int32_t>(pairs.size()));
    for (int p = 0; p < kN; ++p) {
      for (std::int32_t q = fi[p]; q < fi[p + 1]; ++q) ASSERT_EQ(pairs[q].i, p);
      for (std::int32_t q = fj[p]; q < fj[p + 1]; ++q) {
        ASSERT_EQ(pairs[by_j[q]].j, p);
        if (q > fj[p]) {
          ASSERT_LT(by_j[q - 1], by_j[q]);
        }
      }
    }
  }
  // 0.03 m per step against a 0.1 m skin: rebuilt every few steps, not
  // every step.
  EXPECT_GT(rebuilds, 20);
  EXPECT_LT(rebuilds, 300);
  EXPECT_GT(touching_seen, 1000);
}

TEST(Broadphase, DisksApproachingHeadOnAreListedBeforeTheyTouch) {
  // Two disks (r = 5 m, gap 0.55 m: not even wide pairs at first, margin
  // 0.25 m) close in at 7.1 mm per step each; the near list (skin 0.1 m) is
  // rebuilt every 7 steps (49.7 mm moved), the fifth time at 248.5 mm, when
  // the gap is 53 mm but both disks are still inside their fat boxes, whose
  // facing sides then overlap by nothing: only re-fattening the boxes of
  // particles within half a skin of their side makes the pair wide, and so
  // near, before it touches (at 275 mm, before the sixth rebuild).
  constexpr double kStep = 0.0071;
  double x[2] = {0.0, 10.55}, y[2] = {0.0, 0.0};
  const double r[2] = {5.0, 5.0};
  Broadphase bp;
  bp.reserve(2);
  bp.set_margin(0.25);
  bp.update(x, y, r, 2);
  ASSERT_TRUE(bp.wide_pairs().empty());
  bool touched = false;
  std::vector<std::int32_t> escaped;
  for (int step = 0; step < 60; ++step) {
    x[0] += kStep;
    x[1] -= kStep;
    escaped.clear();
    for (int k = 0; k < 2; ++k) {
      if (bp.escaped(k, x[k], y[k])) escaped.push_back(k);
    }
    bp.update_escaped(x, y, r, 2, escaped);
    if (x[1] - x[0] < r[0] + r[1]) {
      touched = true;
      ASSERT_EQ(bp.pairs().size(), 1u) << "step " << step;
    }
  }
  EXPECT_TRUE(touched);
}

TEST(World, StepCountEqualsRepeatedSingleSteps) {
  // step(n) closes each step and opens the next in one pass over the
  // particles: the same operations, so the same bits as n calls of step(),
  // with every effect that enters that pass (contacts, tree gravity, drag,
  // escapes from the near list) and with contacts alone (the pass then adds
  // nothing to the contact totals), on one and two threads (which must
  // agree too: two threads split the ~6000 contacts of this dense lattice
  // into two chunks, with gathered particles).
  for (const bool contacts_only : {false, true}) {
    std::vector<std::uint64_t> hashes;
    for (const int threads : {1, 2}) {
      for (const int chunk : {1, 7, 120}) {
        World w = test::make_cluster(55, threads);
        Effects e = w.def().effects;
        if (contacts_only) {
          e.gravity = GravityMode::kNone;
        } else {
          e.gravity_method = GravityMethod::kTree;
          e.gravity_every = 2;  // refresh steps beside the tree, the others in two chunks
          e.viscous_damping = 0.05;
        }
        w.set_effects(e);
        // Fast particles leave their places in the near list.
        for (int p = 0; p < w.size(); p += 11) w.set_velocity(p, 0.4, -0.3);
        for (int done = 0; done < 120; done += chunk) w.step(std::min(chunk, 120 - done));
        ASSERT_EQ(w.step_count(), 120);
        ASSERT_GT(w.contacts().size(), 4096u);
        hashes.push_back(w.state_hash());
      }
    }
    for (std::size_t k = 1; k < hashes.size(); ++k) {
      EXPECT_EQ(hashes[0], hashes[k]) << "contacts only " << contacts_only << ", run " << k
                                      << " (threads 1, 1, 1, 2, 2, 2; chunks 1, 7, 120)";
    }
  }
}

TEST(World, StepDoesNotAllocateOnceWarm) {
  {
    WorldDef def = free_def(500, 1e-3);
    def.effects.gravity = GravityMode::kSelf;
    World w(def);
    test::fill_gas(w, 500, 11);
    w.step(50);  // warm-up: reservations settle
    const long before = g_allocations.load();
    w.step(200);
    EXPECT_EQ(g_allocations.load() - before, 0);
  }
  // Two threads on a dense cluster with tree gravity every other step: the
  // contact stage beside the tree build, two chunks with gathered
  // particles, the in-place contact moves, single steps and runs.
  World w = test::make_cluster(40, 2);
  Effects e = w.def().effects;
  e.gravity_method = GravityMethod::kTree;
  e.gravity_every = 2;
  w.set_effects(e);
  w.step(50);
  const long before = g_allocations.load();
  for (int k = 0; k < 20; ++k) w.step();
  w.step(80);
  EXPECT_EQ(g_allocations.load() - before, 0) << "two threads";
  EXPECT_GT(w.contacts().size(), 2048u);
}

TEST(World, StepDoesNotAllocateAfterWarmUp) {
  // warm_up() settles the first steps' allocations (1 and 2 threads, tree
  // gravity every 5 steps, sliced and not) and changes no bits.
  for (int threads : {1, 2}) {
    for (bool sliced : {false, true}) {
      auto make = [&] {
        World w = test::make_cluster(40, threads);
        Effects e = w.def().effects;
        e.gravity_method = GravityMethod::kTree;
        e.gravity_every = 5;
        e.gravity_sliced = sliced;
        w.set_effects(e);
        return w;
      };
      World reference = make();
      reference.step(60);
      World w = make();
      w.warm_up();
      const long before = g_allocations.load();
      for (int k = 0; k < 10; ++k) w.step();
      w.step(50);
      EXPECT_EQ(g_allocations.load() - before, 0) << threads << " threads, sliced " << sliced;
      EXPECT_EQ(w.state_hash(), reference.state_hash()) << threads << " threads, sliced " << sliced;
    }
  }
}

TEST(World, RejectsBadDefinitionsAndParticles) {
  WorldDef def = free_def(2, 1e-3);
  def.dt = 0;
  EXPECT_THROW(World{def}, Error);
  def = free_def(0, 1e-3);
  EXPECT_THROW(World{def}, Error);
  def = free_def(2, 1e-3, 1.5);
  EXPECT_THROW(World{def}, Error);
  World w(free_def(1, 1e-3));
  EXPECT_THROW(w.add_particle({.radius = -1}), Error);
  EXPECT_THROW(w.add_particle({.x = NAN, .radius = 1}), Error);
  w.add_particle({.radius = 1});
  EXPECT_THROW(w.add_particle({.radius = 1}), Error);  // full
  EXPECT_THROW(w.set_velocity(5, 0, 0), Error);
}

TEST(World, TooLargeDtIsReportedWithPairAndSafeDt) {
  // 10 m spheres at 5 m/s need dt ~ 1e-3 s; 0.5 s drives them 2.5 m deep.
  // Also with tree gravity on two threads, where the contact stage runs on
  // the second thread while the first builds the tree: the error must
  // still reach the caller.
  for (const bool tree_on_two_threads : {false, true}) {
    WorldDef def = free_def(2, 0.5, 1.0);
    if (tree_on_two_threads) {
      def.threads = 2;
      def.effects.gravity = GravityMode::kSelf;
      def.effects.gravity_method = GravityMethod::kTree;
    }
    World w(def);
    w.add_particle({.x = -5.01, .radius = 5, .vx = 2.5});
    w.add_particle({.x = 5.01, .radius = 5, .vx = -2.5});
    try {
      w.step(100);
      FAIL() << "no error";
    } catch (const Error& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("particles 0 and 1"), std::string::npos) << m;
      EXPECT_NE(m.find("safe dt"), std::string::npos) << m;
      EXPECT_NE(m.find("step "), std::string::npos) << m;
    }
  }
}

TEST(World, ContactErrorLeavesTheSameStateOnAnyThreadCount) {
  // On two threads the contact pass's team goes on to the particle pass
  // in the same parallel region; when the contacts are about to be reported
  // (here: one sphere driven deep into its neighbour) it must not, so that
  // the world stays exactly where one thread leaves it: after the failing
  // step's drift, before its forces are applied, with complete contact
  // totals (two chunks leave some to the particle pass) and, with tree
  // gravity, the refreshed gravity (two threads refresh it beside the
  // contact stage, one thread first). Also in step(1), whose failing step
  // has no drift after it.
  for (const bool gravity : {false, true}) {
    for (const int run : {200, 1}) {
      std::vector<std::string> messages;
      std::vector<std::uint64_t> hashes;
      std::vector<std::vector<double>> states;
      for (const int threads : {1, 2}) {
        World w = test::make_cluster(55, threads);
        Effects e = w.def().effects;
        e.gravity = gravity ? GravityMode::kSelf : GravityMode::kNone;
        e.gravity_method = GravityMethod::kTree;
        e.gravity_every = 1;  // the failing step refreshes gravity
        e.viscous_damping = gravity ? 0.05 : 0.0;
        w.set_effects(e);
        w.step(3);
        // Two chunks on two threads (contacts only; with the tree refreshed
        // every step, the contact stage runs beside it as one chunk).
        ASSERT_GT(w.contacts().size(), 4096u);
        const int p = 55 * 40 + 30;  // past the middle of the ids: the second chunk
        w.set_velocity(p, 60.0, 0.0);
        try {
          for (int k = 0; k < 200; k += run) w.step(run);
          FAIL() << "no error on " << threads << " thread(s)";
        } catch (const Error& err) {
          messages.push_back(err.what());
        }
        EXPECT_LT(w.step_count(), 203);
        hashes.push_back(w.state_hash());
        auto kinematics = [&w] {
          const StateView v = w.state();
          std::vector<double> all;
          for (const auto& a : {v.x, v.y, v.vx, v.vy, v.angle, v.omega}) {
            all.insert(all.end(), a.begin(), a.end());
          }
          return all;
        };
        states.push_back(kinematics());
        // Stepping on evaluates the forces again first (not kicking with
        // stale totals): it meets the same overlap before anything moves.
        EXPECT_THROW(w.step(), Error);
        states.push_back(kinematics());
      }
      const std::string where = std::string(gravity ? "tree gravity" : "contacts only") +
                                ", steps of " + std::to_string(run);
      ASSERT_EQ(messages.size(), 2u) << where;
      EXPECT_NE(messages[0].find("too large"), std::string::npos) << messages[0];
      EXPECT_EQ(messages[0], messages[1]) << where;
      EXPECT_EQ(hashes[0], hashes[1]) << where << ": the whole state after the error";
      ASSERT_EQ(states.size(), 4u);
      for (std::size_t k = 1; k < states.size(); ++k) {
        ASSERT_EQ(states[0].size(), states[k].size());
        EXPECT_EQ(
            std::memcmp(states[0].data(), states[k].data(), states[0].size() * sizeof(double)), 0)
            << where << ", state " << k
            << " (1 thread after the error, after a retry; 2 threads, the same)";
      }
    }
  }
}

TEST(World, CoincidentParticlesAreReported) {
  World w(free_def(2, 1e-3));
  w.add_particle({.x = 1, .y = 1, .radius = 1});
  w.add_particle({.x = 1, .y = 1, .radius = 1});
  EXPECT_THROW(w.step(), Error);
}

}  // namespace
}  // namespace rubble
