// ab_driver.cpp — times two builds of the engine against each other in one
// process (bench/ab/compare builds them and runs this).
//
//   ab_driver A.so B.so world THREADS GRAVITY TILES BLOCKS STEPS AGGREGATE
//   ab_driver A.so B.so tree  THREADS BLOCKS CALLS AGGREGATE
//
// Each build gets its own copy of the same case. Blocks of STEPS steps (or
// CALLS tree calls) alternate A, B, B, A, A, B, ...: on a shared machine the
// speed drifts by tens of percent over seconds to minutes, and a block of
// each, back to back, sees the same drift. Printed: each build's median and
// fastest block, and the quartiles of the per-pair ratio B/A, the figure to
// quote; then whether both builds ended in the same bits.
#include <dlfcn.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace {

struct Build {
  void* (*world_make)(const char*, int, int, int);
  void (*world_step)(void*, int);
  std::uint64_t (*world_hash)(void*);
  void* (*tree_make)(const char*, int);
  void (*tree_run)(void*, int);
  std::uint64_t (*tree_hash)(void*);
};

template <class F>
F symbol(void* lib, const char* name) {
  void* s = dlsym(lib, name);
  if (s == nullptr) {
    std::fprintf(stderr, "ab_driver: %s\n", dlerror());
    std::exit(2);
  }
  return reinterpret_cast<F>(s);
}

Build load(const char* path) {
  // RTLD_DEEPBIND: each build resolves its own symbols first.
  void* lib = dlopen(path, RTLD_NOW | RTLD_LOCAL | RTLD_DEEPBIND);
  if (lib == nullptr) {
    std::fprintf(stderr, "ab_driver: %s\n", dlerror());
    std::exit(2);
  }
  return {symbol<void* (*)(const char*, int, int, int)>(lib, "ab_world_make"),
          symbol<void (*)(void*, int)>(lib, "ab_world_step"),
          symbol<std::uint64_t (*)(void*)>(lib, "ab_world_hash"),
          symbol<void* (*)(const char*, int)>(lib, "ab_tree_make"),
          symbol<void (*)(void*, int)>(lib, "ab_tree_run"),
          symbol<std::uint64_t (*)(void*)>(lib, "ab_tree_hash")};
}

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5)];
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: see bench/ab/ab_driver.cpp\n");
    return 2;
  }
  const Build b[2] = {load(argv[1]), load(argv[2])};
  const std::string mode = argv[3];
  const bool tree = mode == "tree";
  if ((tree && argc != 8) || (!tree && argc != 10)) {
    std::fprintf(stderr, "ab_driver: wrong arguments for mode '%s'\n", mode.c_str());
    return 2;
  }
  const int threads = std::atoi(argv[4]);
  const int blocks = std::atoi(tree ? argv[5] : argv[7]);
  const int per_block = std::atoi(tree ? argv[6] : argv[8]);
  const char* aggregate = tree ? argv[7] : argv[9];
  void* c[2];
  for (int v = 0; v < 2; ++v) {
    if (tree) {
      c[v] = b[v].tree_make(aggregate, threads);
      b[v].tree_run(c[v], 2);  // warm-up: buffers sized, order sorted once
    } else {
      c[v] = b[v].world_make(aggregate, threads, std::atoi(argv[5]), std::atoi(argv[6]));
      b[v].world_step(c[v], 100);  // warm-up: reservations settle
    }
  }
  std::vector<double> t[2];
  for (int k = 0; k < blocks; ++k) {
    for (int i = 0; i < 2; ++i) {
      const int v = (k % 2 == 0) ? i : 1 - i;
      const auto t0 = std::chrono::steady_clock::now();
      if (tree) {
        b[v].tree_run(c[v], per_block);
      } else {
        b[v].world_step(c[v], per_block);
      }
      const std::chrono::duration<double, std::milli> dt = std::chrono::steady_clock::now() - t0;
      t[v].push_back(dt.count() / per_block);
    }
  }
  std::vector<double> ratio(static_cast<std::size_t>(blocks));
  for (std::size_t k = 0; k < ratio.size(); ++k) ratio[k] = t[1][k] / t[0][k];
  const std::uint64_t h0 = tree ? b[0].tree_hash(c[0]) : b[0].world_hash(c[0]);
  const std::uint64_t h1 = tree ? b[1].tree_hash(c[1]) : b[1].world_hash(c[1]);
  const char* unit = tree ? "ms per call" : "ms per step";
  std::printf("A: median %.4f, fastest block %.4f %s\n", quantile(t[0], 0.5), quantile(t[0], 0),
              unit);
  std::printf("B: median %.4f, fastest block %.4f %s\n", quantile(t[1], 0.5), quantile(t[1], 0),
              unit);
  std::printf("B/A over %d pairs of blocks: median %.3f (quartiles %.3f, %.3f)\n", blocks,
              quantile(ratio, 0.5), quantile(ratio, 0.25), quantile(ratio, 0.75));
  std::printf("results: %s\n", h0 == h1 ? "the same bits" : "DIFFERENT bits");
  return 0;
}
