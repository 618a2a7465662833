cmake_minimum_required(VERSION 3.25)
project(rubble VERSION 0.1.0 LANGUAGES C CXX)

# rubble: 2D soft-sphere DEM of self-gravitating granular aggregates.
# Layout: engine/ (step library), render/ (OSMesa renderer; render/record: a
# record drawn with it), console/ (progress display, option checks),
# reproduce/ (the paper reproduction), bench/commands/ (`rubble bench`), cli/
# (the `rubble` tool's commands), tests/ (GoogleTest through CTest), bench/
# (Google Benchmark).

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(RUBBLE_WERROR "Treat warnings in rubble's own code as errors" ON)
option(RUBBLE_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(RUBBLE_NATIVE "Optimise for this machine's CPU (-march=native)" ON)
option(RUBBLE_BUILD_TESTS "Build the test suite" ON)
option(RUBBLE_BUILD_BENCH "Build the Google Benchmark microbenchmarks" ON)
option(RUBBLE_FUZZ "Build libFuzzer targets (requires clang)" OFF)
option(RUBBLE_ENGINE_ONLY "Build only the step library (no renderer, no CLI)" OFF)
option(RUBBLE_PYTHON "Build the Python module `rubble` when pybind11 and Python 3 are found" ON)

# The binary lands at build/rubble.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# No Eigen: the analysis layer's 2x2 tensors are stored and summed as flat
# (N x 4) arrays in the record's own layout, its one symmetric 2x2
# eigenvector is a closed form (atan2), its tail fit a mean; see
# docs/architecture.md, "Dependencies".
find_package(box2d REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
if(NOT RUBBLE_ENGINE_ONLY)
  find_package(PNG REQUIRED)
  find_package(Freetype REQUIRED)
  find_package(Threads REQUIRED)
  find_package(CLI11 REQUIRED)
  pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
  pkg_check_modules(FFMPEG REQUIRED IMPORTED_TARGET libavcodec libavformat libavutil)
endif()

# The Python module (python/): an optional component, on when Python 3's
# headers and pybind11 are found (not with sanitizers: the interpreter is not
# instrumented). The static libraries it links are then built
# position-independent; -fno-semantic-interposition keeps GCC inlining and
# specialising across functions as in a non-PIC build.
set(RUBBLE_WITH_PYTHON OFF)
if(RUBBLE_PYTHON AND NOT RUBBLE_ENGINE_ONLY AND NOT RUBBLE_SANITIZE)
  # The interpreter whose numpy, h5py and pytest scripts/deps installs
  # (Debian's), unless -DPython3_EXECUTABLE=... names another one.
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 COMPONENTS Interpreter Development.Module)
  if(Python3_FOUND)
    set(PYBIND11_FINDPYTHON ON)
    find_package(pybind11 CONFIG QUIET)
  endif()
  if(Python3_FOUND AND pybind11_FOUND)
    set(RUBBLE_WITH_PYTHON ON)
    set(CMAKE_POSITION_INDEPENDENT_CODE ON)
    add_compile_options(-fno-semantic-interposition)
  endif()
endif()
message(STATUS "rubble: Python module ${RUBBLE_WITH_PYTHON}")

# Compile options for rubble's own targets (never for dependencies).
# -ffp-contract=off: no FMA contraction, so results do not depend on how the
# compiler fuses multiply-adds; together with fixed summation orders this keeps
# states bitwise identical for any thread count. (Where a fused multiply-add
# is wanted it is written out: std::fma in the tree gravity's float fields,
# in builds for CPUs with FMA; see fmadd() in engine/src/gravity/gravity_tree.cpp.)
# -fno-trapping-math: we never read floating-point exception flags, so the
# compiler may evaluate both sides of a select (a division or sqrt on a lane
# that is then discarded); without it GCC 12 keeps the contact law's
# Coulomb and rolling caps as branches and leaves that loop scalar on AVX2
# (3x slower). It changes no value: no reassociation, no contraction.
add_library(rubble_options INTERFACE)
target_compile_options(rubble_options INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
  -ffp-contract=off -fno-math-errno -fno-trapping-math)
if(RUBBLE_WERROR)
  target_compile_options(rubble_options INTERFACE -Werror)
endif()
if(RUBBLE_NATIVE)
  target_compile_options(rubble_options INTERFACE -march=native)
endif()
if(RUBBLE_SANITIZE)
  # GCC 12 warns "may be used uninitialized" inside libstdc++'s <regex>
  # under -fsanitize=address (instrumentation defeats its flow analysis; the
  # GCC manual warns of false positives with sanitizers), fatal with -Werror.
  target_compile_options(rubble_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined -Wno-maybe-uninitialized)
  target_link_options(rubble_options INTERFACE -fsanitize=address,undefined)
endif()

# Version and git revision, recorded in every HDF5 file.
execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
  OUTPUT_VARIABLE RUBBLE_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT RUBBLE_GIT_REVISION)
  set(RUBBLE_GIT_REVISION "unknown")
endif()

add_subdirectory(engine)
if(NOT RUBBLE_ENGINE_ONLY)
  add_subdirectory(console)
  add_subdirectory(render)
  add_subdirectory(reproduce)
  # `rubble bench`'s commands, always built with the tool (bench/ itself,
  # the Google Benchmark binaries, is optional: RUBBLE_BUILD_BENCH).
  add_subdirectory(bench/commands)
  add_subdirectory(cli)
endif()
add_subdirectory(examples)
if(RUBBLE_WITH_PYTHON)
  if(RUBBLE_BUILD_TESTS)
    enable_testing()  # python/ registers its pytest suite
  endif()
  add_subdirectory(python)
endif()

if(RUBBLE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(RUBBLE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(RUBBLE_FUZZ)
  add_subdirectory(fuzz)
endif()
