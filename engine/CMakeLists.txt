# engine/: the step library, split into small static libraries by concern so
# that each builds and tests on its own. rubble::engine links them all.

# Self-gravity: direct summation, Barnes-Hut tree, nondimensional units, and
# the disk-shaped test aggregates of tests and benchmarks.
add_library(rubble_gravity STATIC
  src/gravity/gravity_direct.cpp
  src/gravity/gravity_tree.cpp
  src/gravity/gravity_tree_build.cpp
  src/gravity/gravity_tree_walk.cpp
  src/gravity/units.cpp
  src/gravity/test_aggregate.cpp)
target_include_directories(rubble_gravity PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(rubble_gravity PRIVATE rubble_options OpenMP::OpenMP_CXX)

# Benchmark yardstick only, never linked into the engine: the textbook direct
# gravity loop built with -ffast-math, to compare gravity_direct against.
add_library(rubble_gravity_baseline STATIC src/gravity/naive_fastmath.cpp)
target_include_directories(rubble_gravity_baseline PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_options(rubble_gravity_baseline PRIVATE -O3 -ffast-math
  $<$<BOOL:${RUBBLE_NATIVE}>:-march=native>)

# Core: world, broadphase, contact model, integrator.
add_library(rubble_core STATIC
  src/material.cpp
  src/broadphase.cpp
  src/contact_kernel.cpp
  src/contact_partition.cpp
  src/contact_stage.cpp
  src/integrate.cpp
  src/step_errors.cpp
  src/world.cpp
  src/world_step.cpp
  src/state_hash.cpp
  src/binary_collision.cpp)
target_include_directories(rubble_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(rubble_core PUBLIC rubble_gravity PRIVATE rubble_options box2d::box2d
  OpenMP::OpenMP_CXX)

# HDF5 records, checkpoints, XDMF sidecars, aggregate files, the analysis of
# a record and its output files, exports (H5MD, LAMMPS dump, XYZ), tables.
add_library(rubble_io STATIC
  src/io/h5.cpp
  src/io/h5_attributes.cpp
  src/io/h5_contacts.cpp
  src/io/h5_bounds.cpp
  src/io/format.cpp
  src/io/checkpoint.cpp
  src/io/record_writer.cpp
  src/io/record_resume.cpp
  src/io/record_reader.cpp
  src/io/record_impact.cpp
  src/io/xdmf.cpp
  src/io/aggregate_writer.cpp
  src/io/record_analysis.cpp
  src/io/analysis_writer.cpp
  src/io/h5md.cpp
  src/io/text_export.cpp
  src/io/table_writer.cpp
  src/io/folder_lock.cpp)
target_include_directories(rubble_io PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_definitions(rubble_io PRIVATE
  RUBBLE_VERSION="${PROJECT_VERSION}" RUBBLE_GIT_REVISION="${RUBBLE_GIT_REVISION}")
# The io layer also writes the library's products (aggregates, analysis
# outputs) and reads a record into the analysis: it stands on rubble_analysis.
target_link_libraries(rubble_io PUBLIC rubble_analysis rubble_core PRIVATE rubble_options
  HDF5::HDF5)

# Analysis: quadrons, particle stress, force chains, propagation metrics.
add_library(rubble_analysis STATIC
  src/analysis/quadrons.cpp
  src/analysis/stress.cpp
  src/analysis/metrics.cpp
  src/analysis/propagation.cpp
  src/analysis/pre_impact.cpp
  src/analysis/world_analysis.cpp
  src/analysis/accuracy.cpp)
target_include_directories(rubble_analysis PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(rubble_analysis PUBLIC rubble_core PRIVATE rubble_options)

# Scenarios: TOML scene files, size distributions, formation, impacts.
add_library(rubble_scenario STATIC
  src/scenario/scenario.cpp
  src/scenario/overrides.cpp
  src/scenario/sweep.cpp
  src/scenario/distributions.cpp
  src/scenario/formation.cpp
  src/scenario/impact.cpp
  src/scenario/renumber.cpp
  src/scenario/runner.cpp
  src/scenario/scenario_diff.cpp)
target_include_directories(rubble_scenario PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(rubble_scenario PUBLIC rubble_io rubble_analysis rubble_core
  PRIVATE rubble_options PkgConfig::TOMLPP)

add_library(rubble_engine INTERFACE)
target_link_libraries(rubble_engine INTERFACE rubble_scenario rubble_analysis rubble_io
  rubble_core rubble_gravity)
add_library(rubble::engine ALIAS rubble_engine)

# --- install: libraries, public headers and the CMake package ------------
# `cmake --install build --prefix P` lets another project write
#   find_package(rubble REQUIRED)
#   target_link_libraries(app PRIVATE rubble::engine)
# with CMAKE_PREFIX_PATH=P. The libraries are static, so their private
# dependencies (Box2D, HDF5, OpenMP, toml++) are link-only usage
# requirements of the exported targets; rubbleConfig.cmake finds them again.
# rubble_options is exported only because static libraries name their private
# link items in the export; its compile flags never reach a consumer
# ($<LINK_ONLY:...>).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(RUBBLE_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/rubble)
set_target_properties(rubble_options PROPERTIES EXPORT_NAME build_options)
foreach(lib gravity core io analysis scenario engine)
  set_target_properties(rubble_${lib} PROPERTIES EXPORT_NAME ${lib})
endforeach()
# The headers need C++20: consumers get it with the target.
target_compile_features(rubble_engine INTERFACE cxx_std_20)
install(TARGETS rubble_options rubble_gravity rubble_core rubble_io rubble_analysis
                rubble_scenario rubble_engine
  EXPORT rubbleTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT rubble_dev
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/rubble DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  COMPONENT rubble_dev FILES_MATCHING PATTERN "*.hpp")
install(EXPORT rubbleTargets NAMESPACE rubble:: DESTINATION ${RUBBLE_INSTALL_CMAKEDIR}
  COMPONENT rubble_dev)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/rubbleConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/rubbleConfig.cmake INSTALL_DESTINATION ${RUBBLE_INSTALL_CMAKEDIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/rubbleConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/rubbleConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/rubbleConfigVersion.cmake
  DESTINATION ${RUBBLE_INSTALL_CMAKEDIR} COMPONENT rubble_dev)
