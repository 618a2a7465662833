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

# The command line (needs the renderer: configure without RUBBLE_ENGINE_ONLY):
# the `rubble` program's own sources, libraries and definitions, with this
# target's LLVMFuzzerTestOneInput instead of main.cpp.
if(TARGET rubble)
  # The tool links MPI::MPI_C when cli/ found MPI; imported targets are
  # visible only in the folder that found them.
  if(RUBBLE_MPI)
    find_package(MPI COMPONENTS C QUIET)
  endif()
  get_target_property(cli_sources rubble SOURCES)
  get_target_property(cli_libs rubble LINK_LIBRARIES)
  get_target_property(cli_defs rubble COMPILE_DEFINITIONS)
  list(FILTER cli_sources EXCLUDE REGEX "main\\.cpp$")
  list(TRANSFORM cli_sources PREPEND ${CMAKE_SOURCE_DIR}/cli/)
  add_executable(fuzz_cli fuzz_cli.cpp ${cli_sources})
  target_include_directories(fuzz_cli PRIVATE ${CMAKE_SOURCE_DIR}/cli ${CMAKE_SOURCE_DIR}/engine/src)
  target_compile_definitions(fuzz_cli PRIVATE ${cli_defs})
  target_link_libraries(fuzz_cli PRIVATE ${cli_libs})
  target_link_options(fuzz_cli PRIVATE -fsanitize=fuzzer)
  set_target_properties(fuzz_cli PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
endif()
