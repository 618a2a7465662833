// step_command.cpp — `rubble bench step`: what one fixed step of a formed
// aggregate costs, stage by stage, and its latency distribution.
//
//   rubble bench step                         N = 3000, threads 1 and 2, 10000 steps
//   rubble bench step --n 500 --threads 2 --json
//   rubble bench step --aggregate /tmp/a.h5   any checkpoint or record
//
// Per configuration (N, threads) the world is rebuilt from the same source,
// one surface particle is struck (as an impact run does), 200 untimed steps
// warm it up (reservations settle), then --steps steps are timed in runs of
// 50 (World::step(50), as a scenario run advances between outputs): full_ms
// is their mean. Then --latency-steps (2000) more steps are timed one step()
// call at a time, as a real-time caller makes them: steady_clock gives
// latency_p50/p99/max_ms and deadline_misses (steps over --deadline-ms), and
// the calling thread's CPU clock (CLOCK_THREAD_CPUTIME_ID) gives cpu_p50/
// p99/max_ms, which leave out time the thread spent preempted (on a loaded
// machine the wall-clock tail is mostly that; on two threads the CPU figure
// is the first thread's, its waits for the second included). Also: the
// very first step() after loading (first_step_ms), the worst of 5 steps
// each after 20 ms asleep (idle_step_ms: worker threads waking up), and the
// page faults during the single steps. --latency-trace PREFIX writes every
// single step (its phase in the gravity cycle, wall and CPU ms) to
// PREFIX.NxT.csv, to tell a stage that lands every k steps from host noise.
// Stage times are World::stage_times() over the runs divided by their
// steps: contact = broadphase + narrow phase +
// force accumulation, gravity = gravity + drag, integrate = kicks and drift.
// The analysis hook is frame_stress() (quadrons + particle stress, what a run
// computes at each output frame), timed separately: the minimum of 20 calls.
// cpu_ms = process CPU time per step (all threads) beside the wall-clock
// full_ms: on a shared machine their gap is time spent preempted, and the
// 1-minute load average is printed with each configuration for that reason.
//
// Particle sources, in order (--source auto): the file given by --aggregate;
// scenarios/aggregates/bidisperse_<N>.h5 (relative to the working folder);
// "tiled": copies of the shipped N = 500 aggregate packed in a disk when N is a
// multiple of 500 (each copy keeps its formed contact network, so the
// contact stage does realistic work); "synthetic": make_test_aggregate()'s
// random disk, which has no contacts at the start (contact cost too low).
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <sys/resource.h>

#include "gravity/test_aggregate.hpp"
#include "io/text_file.hpp"
#include "lammps_inputs.hpp"
#include "measure.hpp"
#include "rubble/bench/commands.hpp"
#include "rubble/console/validate.hpp"
#include "rubble/error.hpp"
#include "rubble/record.hpp"
#include "rubble/runner.hpp"
#include "rubble/world.hpp"
#include "rubble/world_analysis.hpp"

namespace rubble::bench {

namespace {

using Clock = std::chrono::steady_clock;

struct Options {
  std::vector<int> n{3000};
  std::vector<int> threads{1, 2};
  int steps = 10000;
  int warmup = 200;
  int analysis_calls = 20;
  int gravity_every = 1;
  bool gravity_sliced = false;  // the tree's groups in gravity_every slices, one per step
  int latency_steps = 2000;     // single step() calls timed for the latency
  double deadline_ms = 1.0;     // a real-time caller's frame budget
  bool no_gravity = false;      // contacts only: what LAMMPS's granular step does
  double strike = 0.05;         // m/s, u_impact ~ 10 on the shipped aggregates
  std::string source = "auto";
  std::string aggregate;
  std::string lammps_dir;  // --export-lammps: write the first packing's LAMMPS inputs here
  bool json = false;
  bool ab_sliced = false;     // --ab-sliced: gravity_every k all at once vs sliced, side by side
  std::string latency_trace;  // --latency-trace: every single step's times as CSV
};

struct Row {
  int n = 0, threads = 0;
  std::string source;
  double dt = 0;
  double contacts = 0;  // mean contacts, sampled after each run of 50 timed steps
  double broadphase_ms = 0, narrow_ms = 0, contact_ms = 0, gravity_ms = 0, integrate_ms = 0;
  double analysis_ms = 0, full_ms = 0, cpu_ms = 0, steps_per_s = 0;
  double load = 0;  // 1-minute load average when the configuration ended
  double median_ms = 0, p99_ms = 0, max_ms = 0;
  // The same steps' CPU time of the calling thread (not counting time
  // preempted: the work, as far as one thread shows it).
  double cpu_median_ms = 0, cpu_p99_ms = 0, cpu_max_ms = 0;
  long deadline_misses = 0;  // single steps over --deadline-ms (wall clock)
  double first_ms = 0;       // the first step() after loading (the forces, first touches)
  double idle_ms = 0;        // max of 5 step() calls each after 20 ms asleep (thread wake-up)
  long minor_faults = 0;     // page faults during the timed single steps
  // Median thread CPU time (ms) of the single steps by their place in the
  // gravity cycle ((step_count + 1) % gravity_every: 0 = the refresh step).
  std::vector<double> cpu_by_phase_ms;
  std::uint64_t hash = 0;
};

// k copies of `tile` on the hexagonal lattice sites nearest the origin (a
// disk-shaped aggregate of aggregates, so gravity sees a compact body as it
// would in a larger formed aggregate), neighbouring copies one largest
// diameter apart; contact history restarts at zero.
World tiled_world(const World& tile, int copies, int threads) {
  const StateView s = tile.state();
  const auto [cx, cy] = centre_of_mass(s);
  double reach = 0, rmax = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    reach = std::max(reach, std::hypot(s.x[i] - cx, s.y[i] - cy) + s.radius[i]);
    rmax = std::max(rmax, s.radius[i]);
  }
  WorldDef def = tile.def();
  def.capacity = copies * tile.size();
  def.threads = threads;
  World w(def);
  const double pitch = 2 * reach + 2 * rmax;
  // Lattice sites sorted by distance (ties by angle): a deterministic disk.
  std::vector<std::array<double, 3>> sites;
  const int rings = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(copies)))) + 1;
  for (int q = -rings; q <= rings; ++q) {
    for (int r = -rings; r <= rings; ++r) {
      const double x = pitch * (q + 0.5 * r), y = pitch * (std::sqrt(3.0) / 2) * r;
      sites.push_back({std::hypot(x, y), x, y});
    }
  }
  std::sort(sites.begin(), sites.end(), [](const auto& a, const auto& b) {
    return a[0] != b[0] ? a[0] < b[0] : std::atan2(a[2], a[1]) < std::atan2(b[2], b[1]);
  });
  for (int c = 0; c < copies; ++c) {
    const double ox = sites[static_cast<std::size_t>(c)][1] - cx;
    const double oy = sites[static_cast<std::size_t>(c)][2] - cy;
    for (std::size_t i = 0; i < s.size(); ++i) w.add_particle(particle_def(s, i, ox, oy));
  }
  return w;
}

// A synthetic disk with the shipped aggregates' material and effects: dt is
// 1/30 of the Hertz time of two small spheres at the strike speed.
World synthetic_world(int n, int threads, double strike) {
  TestAggregateDef ad;
  ad.n = n;
  const TestAggregate a = make_test_aggregate(ad);
  WorldDef def = default_world_def();
  def.capacity = n;
  def.threads = threads;
  def.dt =
      hertz_contact_time(def.material, ad.small_radius, ad.small_radius, std::max(strike, 1e-3)) /
      30;
  World w(def);
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    w.add_particle({.x = a.x[k], .y = a.y[k], .radius = a.radius[k]});
  }
  return w;
}

std::string shipped(int n) {
  return "scenarios/aggregates/bidisperse_" + std::to_string(n) + ".h5";
}

World make_world(const Options& o, int n, int threads, std::string& source) {
  namespace fs = std::filesystem;
  const bool any = o.source == "auto";
  if (!o.aggregate.empty() && (any || o.source == "file")) {
    source = o.aggregate;
    return load_checkpoint(o.aggregate, threads);
  }
  if ((any || o.source == "file") && fs::exists(shipped(n))) {
    source = shipped(n);
    return load_checkpoint(shipped(n), threads);
  }
  if ((any || o.source == "tiled") && n % 500 == 0 && fs::exists(shipped(500))) {
    source = "tiled " + std::to_string(n / 500) + " x " + shipped(500);
    return tiled_world(load_checkpoint(shipped(500), threads), n / 500, threads);
  }
  if (any || o.source == "synthetic") {
    source = "synthetic disk (make_test_aggregate)";
    return synthetic_world(n, threads, o.strike);
  }
  throw Error("bench step: no particle source '" + o.source + "' for N = " + std::to_string(n) +
              " (file needs --aggregate or " + shipped(n) + ", tiled needs N a multiple of 500)");
}

// The particle farthest from the centre of mass, struck towards it.
void strike_surface(World& w, double speed) {
  if (speed <= 0 || w.size() == 0) return;
  const StateView s = w.state();
  const auto [cx, cy] = centre_of_mass(s);
  int far = 0;
  double best = -1;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double d = std::hypot(s.x[i] - cx, s.y[i] - cy);
    if (d > best) {
      best = d;
      far = static_cast<int>(i);
    }
  }
  const auto f = static_cast<std::size_t>(far);
  const double ux = (cx - s.x[f]) / best, uy = (cy - s.y[f]) / best;
  w.set_velocity(far, s.vx[f] + speed * ux, s.vy[f] + speed * uy);
}

long minor_faults() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_minflt + u.ru_majflt;
}

// Value at quantile q of sorted values (nearest rank above q*(n-1)).
double at_quantile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return 0;
  const auto k = static_cast<std::size_t>(std::ceil(q * static_cast<double>(sorted.size() - 1)));
  return sorted[std::min(k, sorted.size() - 1)];
}

// One CSV line per single step, in the order run: which step of the
// gravity cycle it was and its wall and thread-CPU milliseconds, so a tail
// can be told apart (a regular stage every k steps against one-off
// preemption); one file per configuration when several are run.
void write_latency_trace(const std::string& path, int n, int threads, const std::vector<int>& phase,
                         const std::vector<double>& wall, const std::vector<double>& cpu) {
  io::TextFile out(path + "." + std::to_string(n) + "x" + std::to_string(threads) + ".csv");
  std::fprintf(out.file(), "step,phase,wall_ms,cpu_ms\n");
  for (std::size_t k = 0; k < wall.size(); ++k) {
    std::fprintf(out.file(), "%zu,%d,%.6g,%.6g\n", k, phase[k], wall[k], cpu[k]);
  }
  out.close();
}

Row run_one(const Options& o, int n, int threads, bool export_lammps) {
  Row r;
  r.threads = threads;
  World w = make_world(o, n, threads, r.source);
  // What the figures mean by a full step: tree gravity at theta =
  // 0.5 evaluated every step (an aggregate file keeps the effects it was
  // formed with, e.g. gravity every 5 steps).
  Effects e = w.def().effects;
  e.gravity = o.no_gravity ? GravityMode::kNone : GravityMode::kSelf;
  e.gravity_method = GravityMethod::kTree;
  e.tree_theta = 0.5;
  e.gravity_every = o.gravity_every;
  e.gravity_sliced = o.gravity_sliced;
  e.viscous_damping = 0;
  w.set_effects(e);
  r.n = w.size();
  r.dt = w.dt();
  strike_surface(w, o.strike);
  if (export_lammps) write_lammps_inputs(w, o.lammps_dir, o.warmup, o.steps);
  {
    const auto t0 = Clock::now();
    w.step();
    r.first_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  }
  w.step(std::max(0, o.warmup - 1));
  w.reset_counters();

  // The cost per step: runs of kRun steps, as a scenario run advances
  // between its outputs (World::step(n)); the contacts are sampled after
  // each run.
  constexpr int kRun = 50;
  double contact_sum = 0;
  int samples = 0;
  const auto t_all = Clock::now();
  const double cpu0 = process_cpu_seconds();
  for (int k = 0; k < o.steps; k += kRun) {
    w.step(std::min(kRun, o.steps - k));
    contact_sum += static_cast<double>(w.contacts().size());
    ++samples;
  }
  const double total_ms = std::chrono::duration<double, std::milli>(Clock::now() - t_all).count();
  r.cpu_ms = 1e3 * (process_cpu_seconds() - cpu0) / o.steps;
  r.load = load_average();
  const StageTimes& st = w.stage_times();
  const double per = 1e3 / o.steps;  // s accumulated -> ms per step
  r.broadphase_ms = per * st.broadphase;
  r.narrow_ms = per * st.contacts;
  r.contact_ms = per * (st.broadphase + st.contacts);
  r.gravity_ms = per * st.gravity;
  r.integrate_ms = per * st.integrate;
  r.full_ms = total_ms / o.steps;
  r.steps_per_s = 1e3 / r.full_ms;
  r.contacts = contact_sum / samples;

  // The latency of single step() calls (real-time use), then the state.
  const auto singles = static_cast<std::size_t>(std::max(1, o.latency_steps));
  std::vector<double> latency(singles), cpu(singles);
  std::vector<int> phase(singles);
  const long faults0 = minor_faults();
  for (std::size_t k = 0; k < singles; ++k) {
    phase[k] = static_cast<int>((w.step_count() + 1) % o.gravity_every);
    const double c0 = thread_cpu_seconds();
    const auto t0 = Clock::now();
    w.step();
    latency[k] = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    cpu[k] = 1e3 * (thread_cpu_seconds() - c0);
  }
  r.minor_faults = minor_faults() - faults0;
  if (!o.latency_trace.empty())
    write_latency_trace(o.latency_trace, n, threads, phase, latency, cpu);
  // A caller idle between frames: the worker threads have gone to sleep.
  for (int k = 0; k < 5; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    const auto t0 = Clock::now();
    w.step();
    r.idle_ms =
        std::max(r.idle_ms, std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  r.hash = w.state_hash();

  r.deadline_misses = static_cast<long>(
      std::count_if(latency.begin(), latency.end(), [&](double l) { return l > o.deadline_ms; }));
  std::sort(latency.begin(), latency.end());
  r.median_ms = at_quantile(latency, 0.5);
  r.p99_ms = at_quantile(latency, 0.99);
  r.max_ms = latency.back();
  for (int p = 0; p < o.gravity_every; ++p) {
    std::vector<double> of;
    for (std::size_t k = 0; k < singles; ++k) {
      if (phase[k] == p) of.push_back(cpu[k]);
    }
    std::sort(of.begin(), of.end());
    r.cpu_by_phase_ms.push_back(at_quantile(of, 0.5));
  }
  std::sort(cpu.begin(), cpu.end());
  r.cpu_median_ms = at_quantile(cpu, 0.5);
  r.cpu_p99_ms = at_quantile(cpu, 0.99);
  r.cpu_max_ms = cpu.back();

  // The analysis hook of an output frame (allocates: outside the step).
  std::vector<double> stress;
  std::vector<std::int32_t> coordination;
  double best = 1e300;
  for (int k = 0; k < o.analysis_calls; ++k) {
    const auto t0 = Clock::now();
    frame_stress(w, stress, coordination);
    best = std::min(best, std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  r.analysis_ms = best;
  return r;
}

void print_text(const Row& r, const Options& o) {
  std::printf("N = %d, threads = %d, %d steps of dt = %.3g s (%s)\n", r.n, r.threads, o.steps, r.dt,
              r.source.c_str());
  std::printf(
      "  contacts %.0f (mean)   %.0f steps/s   CPU %.4f ms/step (all threads)   load %.1f\n",
      r.contacts, r.steps_per_s, r.cpu_ms, r.load);
  std::printf(
      "  per step (ms): contact %.4f (broadphase %.4f, narrow %.4f)  gravity %.4f  "
      "integrate %.4f  full %.4f\n",
      r.contact_ms, r.broadphase_ms, r.narrow_ms, r.gravity_ms, r.integrate_ms, r.full_ms);
  std::printf(
      "  latency (ms, %d single steps): p50 %.4f  p99 %.4f  max %.4f  deadline %.3g ms missed "
      "%ld\n",
      o.latency_steps, r.median_ms, r.p99_ms, r.max_ms, o.deadline_ms, r.deadline_misses);
  std::printf("  thread CPU per step (ms): p50 %.4f  p99 %.4f  max %.4f\n", r.cpu_median_ms,
              r.cpu_p99_ms, r.cpu_max_ms);
  if (r.cpu_by_phase_ms.size() > 1) {
    std::printf("  thread CPU p50 by (step + 1) %% gravity_every (ms):");
    for (double c : r.cpu_by_phase_ms) std::printf(" %.4f", c);
    std::printf("\n");
  }
  std::printf("  first step %.3f ms, after 20 ms idle %.3f ms (max of 5), page faults %ld\n",
              r.first_ms, r.idle_ms, r.minor_faults);
  std::printf("  analysis hook (frame_stress, per output frame): %.3f ms\n", r.analysis_ms);
  std::printf("  state hash %016llx\n", static_cast<unsigned long long>(r.hash));
  std::fflush(stdout);
}

void print_json(const Row& r, const Options& o) {
  std::printf(
      "{\"n\": %d, \"threads\": %d, \"steps\": %d, \"dt\": %.6g, \"source\": \"%s\", "
      "\"particles\": %d, \"contacts\": %.1f, \"contact_ms\": %.6g, \"broadphase_ms\": %.6g, "
      "\"narrow_ms\": %.6g, \"gravity_ms\": %.6g, \"integrate_ms\": %.6g, \"analysis_ms\": %.6g, "
      "\"full_ms\": %.6g, \"cpu_ms\": %.6g, \"steps_per_s\": %.6g, \"latency_median_ms\": %.6g, "
      "\"latency_p50_ms\": %.6g, \"latency_p99_ms\": %.6g, \"latency_max_ms\": %.6g, "
      "\"deadline_ms\": %.6g, \"deadline_misses\": %ld, \"latency_steps\": %d, "
      "\"cpu_p50_ms\": %.6g, \"cpu_p99_ms\": %.6g, \"cpu_max_ms\": %.6g, "
      "\"first_step_ms\": %.6g, \"idle_step_ms\": %.6g, \"page_faults\": %ld, "
      "\"gravity_every\": %d, \"gravity_sliced\": %s, \"load\": %.2f, "
      "\"state_hash\": \"%016llx\"}\n",
      r.n, r.threads, o.steps, r.dt, r.source.c_str(), r.n, r.contacts, r.contact_ms,
      r.broadphase_ms, r.narrow_ms, r.gravity_ms, r.integrate_ms, r.analysis_ms, r.full_ms,
      r.cpu_ms, r.steps_per_s, r.median_ms, r.median_ms, r.p99_ms, r.max_ms, o.deadline_ms,
      r.deadline_misses, o.latency_steps, r.cpu_median_ms, r.cpu_p99_ms, r.cpu_max_ms, r.first_ms,
      r.idle_ms, r.minor_faults, o.gravity_every, o.gravity_sliced ? "true" : "false", r.load,
      static_cast<unsigned long long>(r.hash));
  std::fflush(stdout);
}

// Side by side in one process (a loaded machine's speed drifts over
// minutes): the same world with gravity every k steps all at once (A) and
// sliced (B), alternating blocks of 10 k single steps, each step's thread
// CPU time recorded. Prints per-step CPU p50/p99/max and mean of each and
// the ratio of the means.
void run_ab(const Options& o, int n, int threads) {
  std::string source;
  World worlds[2] = {make_world(o, n, threads, source), make_world(o, n, threads, source)};
  for (int v = 0; v < 2; ++v) {
    Effects e = worlds[v].def().effects;
    e.gravity = GravityMode::kSelf;
    e.gravity_method = GravityMethod::kTree;
    e.tree_theta = 0.5;
    e.gravity_every = o.gravity_every;
    e.gravity_sliced = v == 1;
    e.viscous_damping = 0;
    worlds[v].set_effects(e);
    strike_surface(worlds[v], o.strike);
    worlds[v].warm_up();
    worlds[v].step(o.warmup);
  }
  std::vector<double> cpu[2];
  const int block = 10 * o.gravity_every;
  for (int done = 0; done < o.latency_steps; done += block) {
    for (int v = 0; v < 2; ++v) {
      for (int k = 0; k < block; ++k) {
        const double c0 = thread_cpu_seconds();
        worlds[v].step();
        cpu[v].push_back(1e3 * (thread_cpu_seconds() - c0));
      }
    }
  }
  double mean[2];
  for (int v = 0; v < 2; ++v) {
    double sum = 0;
    for (double c : cpu[v]) sum += c;
    mean[v] = sum / static_cast<double>(cpu[v].size());
    std::sort(cpu[v].begin(), cpu[v].end());
  }
  std::printf(
      "{\"n\": %d, \"threads\": %d, \"gravity_every\": %d, \"steps\": %zu, \"load\": %.1f, "
      "\"all_cpu_p50_ms\": %.6g, \"all_cpu_p99_ms\": %.6g, \"all_cpu_max_ms\": %.6g, "
      "\"all_cpu_mean_ms\": %.6g, \"sliced_cpu_p50_ms\": %.6g, \"sliced_cpu_p99_ms\": %.6g, "
      "\"sliced_cpu_max_ms\": %.6g, \"sliced_cpu_mean_ms\": %.6g, \"mean_ratio\": %.4f}\n",
      worlds[0].size(), threads, o.gravity_every, cpu[0].size(), load_average(),
      at_quantile(cpu[0], 0.5), at_quantile(cpu[0], 0.99), cpu[0].back(), mean[0],
      at_quantile(cpu[1], 0.5), at_quantile(cpu[1], 0.99), cpu[1].back(), mean[1],
      mean[1] / mean[0]);
  std::fflush(stdout);
}

void run(const Options& o) {
  if (o.ab_sliced) {
    for (int n : o.n) {
      for (int t : o.threads) run_ab(o, n, t);
    }
    return;
  }
  if (o.steps < 1) throw Error("bench step: --steps must be >= 1");
  for (int n : o.n) {
    if (n < 2) throw Error("bench step: --n must be >= 2");
    std::uint64_t first_hash = 0;
    for (std::size_t t = 0; t < o.threads.size(); ++t) {
      if (o.threads[t] < 1) throw Error("bench step: --threads must be >= 1");
      const bool first = n == o.n.front() && t == 0;
      const Row r = run_one(o, n, o.threads[t], first && !o.lammps_dir.empty());
      if (o.json) {
        print_json(r, o);
      } else {
        print_text(r, o);
      }
      // The same work for every thread count: the states must agree bitwise.
      if (t == 0) first_hash = r.hash;
      if (r.hash != first_hash) {
        throw Error("bench step: N = " + std::to_string(n) + ": state hash differs between " +
                    std::to_string(o.threads[0]) + " and " + std::to_string(o.threads[t]) +
                    " threads (determinism broken)");
      }
    }
  }
}

}  // namespace

void add_step_command(CLI::App& bench) {
  auto opts = std::make_shared<Options>();
  auto* cmd = bench.add_subcommand(
      "step", "Cost of one step by stage, and per-step latency percentiles (real-time use)");
  cmd->add_option("--n", opts->n, "Particles (one configuration each; see --source)")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--threads", opts->threads, "Worker threads (one configuration each)")
      ->check(console::integer_in(1, kMaxThreads))
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--steps", opts->steps, "Timed steps per configuration")->capture_default_str();
  cmd->add_option("--gravity-every", opts->gravity_every, "Refresh tree gravity every k steps")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--gravity-sliced", opts->gravity_sliced,
                "Spread each tree build's evaluation over the gravity_every steps it serves");
  cmd->add_option("--latency-steps", opts->latency_steps,
                  "Single step() calls timed for the latency percentiles")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--deadline-ms", opts->deadline_ms,
                  "Frame budget (ms): single steps over it count as deadline_misses")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--ab-sliced", opts->ab_sliced,
                "Per-step CPU time of gravity every k steps all at once vs sliced, "
                "alternating blocks in one process (JSON lines)");
  cmd->add_option("--latency-trace", opts->latency_trace,
                  "Also write each single step's phase, wall and CPU ms to PREFIX.NxT.csv");
  cmd->add_flag("--no-gravity", opts->no_gravity,
                "Contacts only (the step LAMMPS's in.contacts times; see --export-lammps)");
  cmd->add_option("--warmup", opts->warmup, "Untimed steps before timing")->capture_default_str();
  cmd->add_option("--strike", opts->strike, "Speed (m/s) given to a surface particle, 0 = none")
      ->capture_default_str();
  cmd->add_option("--source", opts->source, "Particles: auto, file, tiled or synthetic")
      ->check(CLI::IsMember({"auto", "file", "tiled", "synthetic"}))
      ->capture_default_str();
  cmd->add_option("--aggregate", opts->aggregate,
                  "Checkpoint or record to load (overrides --n; default: the shipped one)");
  cmd->add_flag("--json", opts->json, "One JSON object per configuration and line");
  cmd->add_option("--export-lammps", opts->lammps_dir,
                  "Also write the struck packing as LAMMPS inputs into this folder "
                  "(bench/lammps/compare)");
  cmd->callback([opts] { run(*opts); });
}

}  // namespace rubble::bench
