// gravity_command.cpp — `rubble bench gravity`: time per evaluation of direct
// summation and of the Barnes-Hut tree, and the tree's force error.
//
//   rubble bench gravity                  N = 3000, threads = 2
//   rubble bench gravity --n 12000 --json one JSON object per line
//   rubble bench gravity --sweep          N = 3000, 12000, 50000, 100000
//
// The aggregate is make_test_aggregate(): N bi-disperse spheres (d = 5 /
// 10 m, equal numbers, rho = 3400) packed at filling 0.77 in a disk. Each
// time is the minimum over repetitions (at least 5 and 0.5 s of work), the
// usual estimator on a shared machine; the tree rows also give the minimum
// process CPU time (all threads), and every N its load average. The tree's error is the relative
// force error per particle against direct summation,
// |a_tree - a_direct| / |a_direct|: median, 99th percentile, max.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <memory>
#include <string>
#include <vector>

#include "gravity/naive_fastmath.hpp"
#include "gravity/test_aggregate.hpp"
#include "measure.hpp"
#include "rubble/bench/commands.hpp"
#include "rubble/console/validate.hpp"
#include "rubble/error.hpp"
#include "rubble/gravity.hpp"
#include "rubble/runner.hpp"

namespace rubble::bench {

namespace {

struct Options {
  int n = 3000;
  int threads = 2;
  bool json = false;
  bool sweep = false;
  int order = 4;
  std::vector<int> sweep_n{3000, 12000, 50000, 100000};
};

constexpr double kThetas[] = {0.3, 0.5, 0.7, 1.0};

// Minimum wall time (s) of fn() over at least 5 runs and 0.5 s in total
// (a single run when one takes longer than 1 s); *cpu (if given) receives
// the minimum process CPU time of a run (all threads): on a shared machine
// a one-thread run's CPU time is what it costs, its wall time includes
// preemption.
template <class Fn>
double time_min(Fn&& fn, double* cpu = nullptr) {
  using clock = std::chrono::steady_clock;
  double best = 1e300, best_cpu = 1e300, total = 0;
  for (int rep = 0; rep < 1000; ++rep) {
    const double c0 = process_cpu_seconds();
    const auto t0 = clock::now();
    fn();
    const double t = std::chrono::duration<double>(clock::now() - t0).count();
    best_cpu = std::min(best_cpu, process_cpu_seconds() - c0);
    best = std::min(best, t);
    total += t;
    if ((rep >= 4 && total >= 0.5) || t > 1.0) break;
  }
  if (cpu != nullptr) *cpu = best_cpu;
  return best;
}

struct Row {
  std::string method;  // "direct", "tree", "naive_fastmath"
  double theta = 0;    // tree only
  int n = 0;
  double ms = 0;
  double cpu_ms = 0;  // minimum process CPU time of a run (all threads)
  double err_median = 0, err_p99 = 0, err_max = 0;
};

void print_json(const Row& r) {
  std::string theta = r.method == "tree" ? std::to_string(r.theta) : "null";
  std::printf(
      "{\"method\": \"%s\", \"theta\": %s, \"n\": %d, \"ms\": %.6g, \"cpu_ms\": %.6g, "
      "\"err_median\": %.4g, \"err_p99\": %.4g, \"err_max\": %.4g, \"load\": %.2f}\n",
      r.method.c_str(), theta.c_str(), r.n, r.ms, r.cpu_ms, r.err_median, r.err_p99, r.err_max,
      load_average());
  std::fflush(stdout);
}

// Least-squares slope of log(t) against log(n).
double fitted_exponent(const std::vector<double>& n, const std::vector<double>& t) {
  const auto k = static_cast<double>(n.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const double lx = std::log(n[i]), ly = std::log(t[i]);
    sx += lx;
    sy += ly;
    sxx += lx * lx;
    sxy += lx * ly;
  }
  return (k * sxy - sx * sy) / (k * sxx - sx * sx);
}

// All rows for one N: direct (threads), the fast-math yardstick and direct
// on 1 thread (for N <= 12000: their cost grows as N^2), the tree at each
// theta with its error against direct.
std::vector<Row> run_one(const Options& o, int n) {
  TestAggregateDef def;
  def.n = n;
  const TestAggregate a = make_test_aggregate(def);
  const GravityInput in{a.x, a.y, a.mass, a.radius};
  const auto un = static_cast<std::size_t>(n);
  std::vector<double> dx(un), dy(un), tx(un), ty(un);
  std::vector<Row> rows;
  const double pairs = static_cast<double>(n) * static_cast<double>(n - 1);

  double cpu_direct = 0;
  const double t_direct = time_min([&] { gravity_direct(in, dx, dy, o.threads); }, &cpu_direct);
  rows.push_back({"direct", 0, n, 1e3 * t_direct, 1e3 * cpu_direct});
  if (!o.json) {
    std::printf("N = %d (disk radius %.1f m), threads = %d, load %.1f\n", n, a.disk_radius,
                o.threads, load_average());
    std::printf("  direct          %10.3f ms   %.3f ns/pair\n", 1e3 * t_direct,
                1e9 * t_direct / pairs);
  }
  if (n <= 12000) {
    const double t_one = time_min([&] { gravity_direct(in, tx, ty, 1); });
    const double t_naive = time_min([&] {
      baseline::naive_direct_fastmath(a.x.data(), a.y.data(), a.mass.data(), un,
                                      in.gravitational_constant, tx.data(), ty.data());
    });
    rows.push_back({"naive_fastmath", 0, n, 1e3 * t_naive});
    if (!o.json) {
      std::printf("  direct, 1 thr   %10.3f ms   %.3f ns/pair\n", 1e3 * t_one, 1e9 * t_one / pairs);
      std::printf("  naive fast-math %10.3f ms   %.3f ns/pair (1 thread; direct / naive = %.2f)\n",
                  1e3 * t_naive, 1e9 * t_naive / pairs, t_one / t_naive);
    }
  }
  GravityTree tree;
  tree.set_order(o.order);
  for (double theta : kThetas) {
    double cpu = 0;
    const double t = time_min([&] { tree.accelerations(in, theta, tx, ty, o.threads); }, &cpu);
    std::vector<double> e(un);
    for (std::size_t i = 0; i < un; ++i) {
      e[i] = std::hypot(tx[i] - dx[i], ty[i] - dy[i]) / std::hypot(dx[i], dy[i]);
    }
    std::sort(e.begin(), e.end());
    Row r{"tree",
          theta,
          n,
          1e3 * t,
          1e3 * cpu,
          e[un / 2],
          e[std::min(un - 1, static_cast<std::size_t>(0.99 * static_cast<double>(n)))],
          e[un - 1]};
    rows.push_back(r);
    if (!o.json) {
      const auto& s = tree.stats();
      std::printf(
          "  tree theta %.1f  %10.3f ms (CPU %.3f)  x%-6.1f err median %.2e p99 %.2e max %.2e   "
          "(%.0f cell + %.0f pair terms per particle)\n",
          theta, r.ms, r.cpu_ms, t_direct / t, r.err_median, r.err_p99, r.err_max,
          static_cast<double>(s.cell_interactions) / n,
          static_cast<double>(s.pair_interactions) / n);
    }
  }
  if (o.json) {
    for (const auto& r : rows) print_json(r);
  }
  std::fflush(stdout);
  return rows;
}

void run(const Options& o) {
  if (o.n < 2) throw Error("rubble bench gravity: --n " + std::to_string(o.n) + ": must be >= 2");
  if (o.threads < 1) throw Error("rubble bench gravity: --threads must be >= 1");
  if (!o.sweep) {
    run_one(o, o.n);
    return;
  }
  // Sweep: per N, then speedups and fitted exponents of time vs N.
  std::vector<double> ns, t_direct;
  std::vector<std::vector<double>> t_tree(std::size(kThetas));
  for (int n : o.sweep_n) {
    const auto rows = run_one(o, n);
    ns.push_back(n);
    for (const auto& r : rows) {
      if (r.method == "direct") t_direct.push_back(r.ms);
      for (std::size_t k = 0; k < std::size(kThetas); ++k) {
        if (r.method == "tree" && r.theta == kThetas[k]) t_tree[k].push_back(r.ms);
      }
    }
  }
  if (o.json) return;
  std::printf("\n%8s %12s", "N", "direct ms");
  for (double th : kThetas) std::printf("   tree %.1f ms  speedup", th);
  std::printf("\n");
  for (std::size_t i = 0; i < ns.size(); ++i) {
    std::printf("%8.0f %12.3f", ns[i], t_direct[i]);
    for (std::size_t k = 0; k < std::size(kThetas); ++k) {
      std::printf("   %12.3f %8.1f", t_tree[k][i], t_direct[i] / t_tree[k][i]);
    }
    std::printf("\n");
  }
  std::printf("fitted exponent (time ~ N^p): direct %.2f", fitted_exponent(ns, t_direct));
  for (std::size_t k = 0; k < std::size(kThetas); ++k) {
    std::printf(", tree %.1f %.2f", kThetas[k], fitted_exponent(ns, t_tree[k]));
  }
  std::printf("\n");
}

}  // namespace

void add_gravity_command(CLI::App& bench) {
  auto opts = std::make_shared<Options>();
  auto* cmd = bench.add_subcommand(
      "gravity", "Time per evaluation of direct and tree gravity, and the tree's force error");
  cmd->add_option("--n", opts->n, "Particles in the disk-shaped aggregate")->capture_default_str();
  cmd->add_option("--threads", opts->threads, "Worker threads")
      ->check(console::integer_in(1, kMaxThreads))
      ->capture_default_str();
  cmd->add_option("--order", opts->order, "Tree expansion order (2 = quadrupole, 4 default)")
      ->capture_default_str();
  cmd->add_flag("--json", opts->json, "One JSON object per line");
  cmd->add_flag("--sweep", opts->sweep, "Scaling sweep over --sweep-n (ignores --n)");
  cmd->add_option("--sweep-n", opts->sweep_n, "Particle counts of the sweep")
      ->capture_default_str();
  cmd->callback([opts] { run(*opts); });
}

}  // namespace rubble::bench
