# bench/: Google Benchmark microbenchmarks of each kernel.
find_package(benchmark REQUIRED)
