# bench/: Google Benchmark microbenchmarks of each kernel.
find_package(benchmark REQUIRED)
add_executable(bench_render bench_render.cpp)
target_link_libraries(bench_render PRIVATE rubble_render rubble_options benchmark::benchmark)
