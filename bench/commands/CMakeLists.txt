# bench/commands/: the subcommands of `rubble bench` (gravity, step, accuracy,
# render; step also writes the LAMMPS inputs of bench/lammps/compare). Always
# built with the tool, which links it; the Google Benchmark binaries of
# bench/ are optional (RUBBLE_BUILD_BENCH).
add_library(rubble_bench_commands STATIC
  src/gravity_command.cpp
  src/step_command.cpp
  src/lammps_inputs.cpp
  src/accuracy_command.cpp
  src/accuracy_runs.cpp
  src/accuracy_report.cpp
  src/render_command.cpp)
target_include_directories(rubble_bench_commands PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(rubble_bench_commands PUBLIC CLI11::CLI11
  PRIVATE rubble_engine rubble_render rubble_console rubble_options
  # gravity_command.cpp, step_command.cpp: the test aggregates (engine/src/gravity) and the
  # -ffast-math yardstick.
  rubble_gravity_baseline)
