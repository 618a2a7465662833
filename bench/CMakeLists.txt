# bench/: Google Benchmark microbenchmarks of each kernel.
find_package(benchmark REQUIRED)
add_executable(bench_render bench_render.cpp)
target_link_libraries(bench_render PRIVATE rubble_render rubble_options benchmark::benchmark)
# CPU time as `rubble bench` measures it (header-only).
target_include_directories(bench_render PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/commands/src)
add_executable(bench_record bench_record.cpp)
target_link_libraries(bench_record PRIVATE rubble_engine rubble_options benchmark::benchmark)
add_executable(bench_gravity bench_gravity.cpp)
target_link_libraries(bench_gravity PRIVATE rubble_gravity rubble_gravity_baseline rubble_options
  benchmark::benchmark)
add_executable(bench_step bench_step.cpp)
target_include_directories(bench_step PRIVATE ${CMAKE_SOURCE_DIR}/engine/src)
target_compile_definitions(bench_step PRIVATE RUBBLE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_link_libraries(bench_step PRIVATE rubble_io rubble_gravity rubble_options box2d::box2d
  benchmark::benchmark)
