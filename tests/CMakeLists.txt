# tests/: one GoogleTest file per source file, registered with CTest.
find_package(GTest REQUIRED)
include(GoogleTest)

# rubble_test(NAME [LIBS lib...] [LABELS label...])
# builds tests/NAME.cpp into an executable and registers its tests.
function(rubble_test name)
  cmake_parse_arguments(ARG "" "" "LIBS;LABELS" ${ARGN})
  add_executable(${name} ${name}.cpp)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  target_link_libraries(${name} PRIVATE rubble_engine rubble_options GTest::gtest_main ${ARG_LIBS})
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/engine/src ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    RUBBLE_SOURCE_DIR="${CMAKE_SOURCE_DIR}" RUBBLE_BINARY_DIR="${CMAKE_BINARY_DIR}")
  set(labels unit)
  if(ARG_LABELS)
    set(labels ${ARG_LABELS})
  endif()
  # The short OpenMP spin that `rubble` itself sets (cli/main.cpp): with
  # libgomp's default spin, two-thread tests run beside each other (ctest -j2
  # on two cores) waste their time slices at barriers, 2.5x the wall time
  # measured for World.StepCountEqualsRepeatedSingleSteps; results do not
  # depend on it.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120
    WORKING_DIRECTORY ${CMAKE_BINARY_DIR}
    PROPERTIES LABELS "${labels}" ENVIRONMENT "GOMP_SPINCOUNT=10000")
endfunction()
rubble_test(test_world)
rubble_test(test_contact)
# The reference scenarios' state hashes, pinned (1 and 2 threads, resumed runs).
rubble_test(test_determinism LIBS HDF5::HDF5)
rubble_test(test_energy)
rubble_test(test_quadrons)
rubble_test(test_particle_areas)
add_dependencies(test_particle_areas rubble)
rubble_test(test_stress)
rubble_test(test_metrics)
rubble_test(test_render_colormap LIBS rubble_render)
rubble_test(test_render_scene LIBS rubble_render)
rubble_test(test_render_image LIBS rubble_render)
rubble_test(test_render_text LIBS rubble_render)
rubble_test(test_render_layers LIBS rubble_render)
rubble_test(test_render_renderer LIBS rubble_render)
rubble_test(test_render_plot LIBS rubble_render)
rubble_test(test_render_video LIBS rubble_render)
rubble_test(test_render_pipeline LIBS rubble_render)
rubble_test(test_record_writer LIBS HDF5::HDF5)
rubble_test(test_record_reader LIBS HDF5::HDF5)
rubble_test(test_checkpoint LIBS HDF5::HDF5)
rubble_test(test_record_xdmf LIBS HDF5::HDF5)
# rubble export's writers (H5MD, LAMMPS dump, XYZ).
rubble_test(test_export LIBS HDF5::HDF5)
rubble_test(test_gravity_direct)
rubble_test(test_gravity_tree)
rubble_test(test_gravity_units)
rubble_test(test_gravity_aggregate)
rubble_test(test_api LIBS HDF5::HDF5)
# The example a new user copies must build and run (examples/embed.cpp).
add_test(NAME example_embed COMMAND embed ${CMAKE_CURRENT_BINARY_DIR}/embed_checkpoint.h5)
set_tests_properties(example_embed PROPERTIES LABELS unit)
# Installs rubble into a temporary prefix and builds tests/install against it.
add_test(NAME install_package COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR}
  -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_package
  -DCXX=${CMAKE_CXX_COMPILER}
  $<$<BOOL:${RUBBLE_WITH_PYTHON}>:-DPYTHON=${Python3_EXECUTABLE}>
  $<$<BOOL:${RUBBLE_WITH_PYTHON}>:-DPYTHON_DIR=${RUBBLE_PYTHON_INSTALL_DIR}>
  -P ${CMAKE_CURRENT_SOURCE_DIR}/install/run_install_test.cmake)
set_tests_properties(install_package PROPERTIES LABELS install TIMEOUT 600)
rubble_test(test_stability LABELS stability)
rubble_test(test_stability_soak LABELS stability)
# rubble reproduce (reproduce/): scenario rewriting, 1D chains, a short quick case.
rubble_test(test_reproduce LIBS rubble_reproduce rubble_console HDF5::HDF5)
add_dependencies(test_reproduce rubble)
rubble_test(test_effects)
rubble_test(test_accuracy)
rubble_test(test_bad_input)
add_dependencies(test_bad_input rubble)
rubble_test(test_distributions)
rubble_test(test_impact)
rubble_test(test_impact_chain)
rubble_test(test_formation)
rubble_test(test_renumber)
add_dependencies(test_renumber rubble)
rubble_test(test_scenario)
rubble_test(test_scenario_refusals)
rubble_test(test_hostile LIBS HDF5::HDF5)
add_dependencies(test_hostile rubble)
# Restarts from a recorded frame; one writer per folder for every command,
# renders that do not overwrite unasked.
rubble_test(test_restart)
add_dependencies(test_restart rubble)
rubble_test(test_writers)
add_dependencies(test_writers rubble)
# The fuzzers' fixed findings, replayed on fuzz/findings.
rubble_test(test_fuzz_findings)
# Every `#pragma omp simd` loop of the hot kernels must be vectorised by the
# compiler (a scalar fallback keeps the results and loses 2-3x, silently):
# GCC's vectoriser report on the release flags, see the script.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_BUILD_TYPE STREQUAL "Release"
   AND NOT RUBBLE_SANITIZE)
  add_test(NAME hot_loops_vectorise
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_hot_loops_vectorise.sh ${CMAKE_BINARY_DIR}
      ${CMAKE_SOURCE_DIR} engine/src/contact_kernel.cpp engine/src/gravity/gravity_tree_walk.cpp
      engine/src/gravity/gravity_direct.cpp)
  set_tests_properties(hot_loops_vectorise PROPERTIES LABELS unit)
endif()
# The kill campaign (tests/crash/kill_campaign.sh): SIGKILLs `rubble run` at
# random instants of a run's whole life and checks every record and every
# resumed run's final hash. 12 kills in the default suite; 500 opt-in with
# `ctest -C crash -L crash` (about 15 minutes).
add_executable(record_check crash/record_check.cpp)
target_link_libraries(record_check PRIVATE rubble_engine rubble_options)
set_target_properties(record_check PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
add_dependencies(record_check rubble)
add_test(NAME crash_kill_short
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/crash/kill_campaign.sh $<TARGET_FILE:rubble>
    $<TARGET_FILE:record_check> 12 ${CMAKE_CURRENT_BINARY_DIR}/crash_short)
set_tests_properties(crash_kill_short PROPERTIES LABELS "unit;crash" TIMEOUT 300)
add_test(NAME crash_kill_campaign CONFIGURATIONS crash
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/crash/kill_campaign.sh $<TARGET_FILE:rubble>
    $<TARGET_FILE:record_check> 500 ${CMAKE_CURRENT_BINARY_DIR}/crash_campaign)
set_tests_properties(crash_kill_campaign PROPERTIES LABELS crash TIMEOUT 36000)
# Overrides and sweep files (rubble/sweep.hpp); the sweep command end to end
# (local workers, MPI when built with it, restart, failing cases).
rubble_test(test_sweep)
rubble_test(test_sweep_cli)
add_dependencies(test_sweep_cli rubble)
find_package(MPI COMPONENTS C QUIET)
if(RUBBLE_MPI AND MPI_C_FOUND AND MPIEXEC_EXECUTABLE)
  target_compile_definitions(test_sweep_cli PRIVATE RUBBLE_TEST_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()
