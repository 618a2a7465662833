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
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120
    WORKING_DIRECTORY ${CMAKE_BINARY_DIR} PROPERTIES LABELS "${labels}")
endfunction()
rubble_test(test_world)
rubble_test(test_quadrons)
rubble_test(test_stress)
rubble_test(test_metrics)
rubble_test(test_record_writer LIBS HDF5::HDF5)
rubble_test(test_record_reader LIBS HDF5::HDF5)
rubble_test(test_checkpoint LIBS HDF5::HDF5)
