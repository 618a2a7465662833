# fuzz/: libFuzzer targets for the two parsers of untrusted input, the
# scenario TOML parser and the HDF5 loaders. Opt-in: configure with clang and
# -DRUBBLE_FUZZ=ON (commands in fuzz/README.md).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "RUBBLE_FUZZ=ON needs clang (libFuzzer): "
                      "CC=clang-14 CXX=clang++-14 cmake -DRUBBLE_FUZZ=ON ...")
endif()

# Every rubble target gets coverage instrumentation and the sanitizers, so a
# finding anywhere in our code aborts the run with a stack; the fuzzer
# binaries themselves link libFuzzer's main.
target_compile_options(rubble_options INTERFACE -fsanitize=fuzzer-no-link,address,undefined
  -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
target_link_options(rubble_options INTERFACE -fsanitize=address,undefined)

function(rubble_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE rubble_engine rubble_options ${ARGN})
  target_compile_definitions(${name} PRIVATE RUBBLE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
endfunction()

rubble_fuzzer(fuzz_scenario)
rubble_fuzzer(fuzz_hdf5)

# Writes the small seed files of fuzz_hdf5 (a checkpoint and a record).
add_executable(fuzz_make_seeds fuzz_make_seeds.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE rubble_engine rubble_options)
target_link_options(fuzz_make_seeds PRIVATE -fsanitize=address,undefined)
set_target_properties(fuzz_make_seeds PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)

# The command line (needs the renderer: configure without RUBBLE_ENGINE_ONLY).
if(TARGET rubble_render)
  find_package(CLI11 CONFIG QUIET)
  set(cli_dir ${CMAKE_SOURCE_DIR}/cli)
  add_executable(fuzz_cli fuzz_cli.cpp ${cli_dir}/cmd_run.cpp ${cli_dir}/cmd_collide.cpp
    ${cli_dir}/cmd_form.cpp ${cli_dir}/cmd_render.cpp ${cli_dir}/cmd_analyze.cpp
    ${cli_dir}/cmd_bench.cpp ${cli_dir}/bench_gravity.cpp ${cli_dir}/bench_accuracy.cpp
    ${cli_dir}/bench_accuracy_runs.cpp ${cli_dir}/bench_accuracy_report.cpp
    ${cli_dir}/bench_step.cpp ${cli_dir}/bench_lammps.cpp ${cli_dir}/cmd_reproduce.cpp
    ${cli_dir}/reproduce_cases.cpp ${cli_dir}/reproduce_chain1d.cpp
    ${cli_dir}/reproduce_figures.cpp ${cli_dir}/reproduce_draw.cpp
    ${cli_dir}/reproduce_maps.cpp ${cli_dir}/reproduce_plots.cpp ${cli_dir}/progress.cpp ${cli_dir}/record_render.cpp)
  target_include_directories(fuzz_cli PRIVATE ${cli_dir} ${CMAKE_SOURCE_DIR}/engine/src)
  target_compile_definitions(fuzz_cli PRIVATE RUBBLE_VERSION="${PROJECT_VERSION}")
  target_link_libraries(fuzz_cli PRIVATE rubble_engine rubble_render rubble_options CLI11::CLI11
    HDF5::HDF5 rubble_gravity_baseline)
  target_link_options(fuzz_cli PRIVATE -fsanitize=fuzzer)
  set_target_properties(fuzz_cli PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
endif()
