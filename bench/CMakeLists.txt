# bench/: Google Benchmark microbenchmarks of each kernel.
find_package(benchmark REQUIRED)
add_executable(bench_render bench_render.cpp)
target_link_libraries(bench_render PRIVATE rubble_render rubble_options benchmark::benchmark)
add_executable(bench_record bench_record.cpp)
target_link_libraries(bench_record PRIVATE rubble_engine rubble_options benchmark::benchmark)
add_executable(bench_gravity bench_gravity.cpp)
target_link_libraries(bench_gravity PRIVATE rubble_gravity rubble_gravity_baseline rubble_options
  benchmark::benchmark)
