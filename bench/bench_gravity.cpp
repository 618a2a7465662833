// bench_gravity.cpp — Google Benchmark microbenchmarks of the gravity
// kernels on the disk-shaped bi-disperse test aggregate (d = 5 / 10 m,
// filling 0.77): direct summation (1 and 2 threads) against the -ffast-math
// textbook loop of the same pairs, and the tree at the four opening angles.
// Counters: ns_per_pair (direct, naive) = time / (N (N - 1)); terms per
// particle (tree).
#include <benchmark/benchmark.h>

#include <map>
#include <vector>

#include "gravity/naive_fastmath.hpp"
#include "gravity/test_aggregate.hpp"
#include "rubble/gravity.hpp"

namespace {

// One aggregate per N, built once per process (the build takes seconds at
// N = 100000 and is not what is measured).
const rubble::TestAggregate& aggregate(int n) {
  static std::map<int, rubble::TestAggregate> cache;
  auto it = cache.find(n);
  if (it == cache.end()) {
    rubble::TestAggregateDef def;
    def.n = n;
    it = cache.emplace(n, rubble::make_test_aggregate(def)).first;
  }
  return it->second;
}

void set_pair_counters(benchmark::State& state, int n) {
  const double pairs = static_cast<double>(n) * (n - 1);
  state.counters["ns_per_pair"] = benchmark::Counter(
      pairs * 1e-9, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

// args: N, threads
void BM_GravityDirect(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  const auto& a = aggregate(n);
  std::vector<double> ax(a.x.size()), ay(a.x.size());
  const rubble::GravityInput in{a.x, a.y, a.mass, a.radius};
  for (auto _ : state) {
    rubble::gravity_direct(in, ax, ay, threads);
    benchmark::DoNotOptimize(ax.data());
  }
  set_pair_counters(state, n);
}
BENCHMARK(BM_GravityDirect)
    ->ArgsProduct({{3000, 12000}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// args: N (one thread)
void BM_GravityNaiveFastMath(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const auto& a = aggregate(n);
  std::vector<double> ax(a.x.size()), ay(a.x.size());
  for (auto _ : state) {
    rubble::baseline::naive_direct_fastmath(a.x.data(), a.y.data(), a.mass.data(), a.x.size(),
                                            6.674e-11, ax.data(), ay.data());
    benchmark::DoNotOptimize(ax.data());
  }
  set_pair_counters(state, n);
}
BENCHMARK(BM_GravityNaiveFastMath)->Arg(3000)->Arg(12000)->Unit(benchmark::kMillisecond);

// args: N, 10 * theta, threads
void BM_GravityTree(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const double theta = 0.1 * static_cast<double>(state.range(1));
  const int threads = static_cast<int>(state.range(2));
  const auto& a = aggregate(n);
  std::vector<double> ax(a.x.size()), ay(a.x.size());
  const rubble::GravityInput in{a.x, a.y, a.mass, a.radius};
  rubble::GravityTree tree;
  tree.accelerations(in, theta, ax, ay, threads);  // warm-up: buffers
  for (auto _ : state) {
    tree.accelerations(in, theta, ax, ay, threads);
    benchmark::DoNotOptimize(ax.data());
  }
  const auto& s = tree.stats();
  state.counters["cell_terms"] = static_cast<double>(s.cell_interactions) / n;
  state.counters["pair_terms"] = static_cast<double>(s.pair_interactions) / n;
}
BENCHMARK(BM_GravityTree)
    ->ArgsProduct({{3000, 12000, 50000, 100000}, {3, 5, 7, 10}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
