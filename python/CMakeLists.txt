# python/: the Python module `rubble` (pybind11). The package is assembled in
# build/python/rubble (the extension _rubble beside the pure-Python files), so
# PYTHONPATH=build/python imports the build tree's module.
pybind11_add_module(_rubble src/module.cpp src/world.cpp src/files.cpp)
target_link_libraries(_rubble PRIVATE rubble_record_render rubble_engine rubble_render rubble_options)
set_target_properties(_rubble PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/rubble)

set(RUBBLE_PY_FILES __init__.py)
foreach(f ${RUBBLE_PY_FILES})
  configure_file(rubble/${f} ${CMAKE_BINARY_DIR}/python/rubble/${f} COPYONLY)
endforeach()

# `cmake --install` puts the package (rubble/__init__.py, rubble/_rubble*.so)
# in RUBBLE_PYTHON_INSTALL_DIR (component rubble_python): by default
# <prefix>/lib/pythonX.Y/site-packages (add it to PYTHONPATH); an absolute
# path installs elsewhere, e.g. the interpreter's own site-packages:
#   -DRUBBLE_PYTHON_INSTALL_DIR=$(python3 -c 'import sysconfig; print(sysconfig.get_path("platlib"))')
include(GNUInstallDirs)
set(RUBBLE_PYTHON_INSTALL_DIR
  "${CMAKE_INSTALL_LIBDIR}/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages"
  CACHE STRING "Where cmake --install puts the Python package rubble (relative: to the prefix)")
install(TARGETS _rubble LIBRARY DESTINATION ${RUBBLE_PYTHON_INSTALL_DIR}/rubble
  COMPONENT rubble_python)
foreach(f ${RUBBLE_PY_FILES})
  install(FILES rubble/${f} DESTINATION ${RUBBLE_PYTHON_INSTALL_DIR}/rubble
    COMPONENT rubble_python)
endforeach()

# pytest through CTest (label unit): the build tree's module, the source
# tree's scenarios, and the `rubble` program to compare `rubble analyze`.
if(RUBBLE_BUILD_TESTS)
  add_test(NAME python_module
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests
    WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
  set_tests_properties(python_module PROPERTIES LABELS unit ENVIRONMENT
    "PYTHONPATH=${CMAKE_BINARY_DIR}/python;RUBBLE_SOURCE_DIR=${PROJECT_SOURCE_DIR};RUBBLE_PROGRAM=$<TARGET_FILE:rubble>;MPLBACKEND=Agg")
endif()
if(RUBBLE_BUILD_TESTS)
  # The plain-Python example must run (a small formation and a short strike).
  add_test(NAME example_strike_py
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/strike.py
      -o ${CMAKE_BINARY_DIR}/tests/example_strike_py --tau-end 5e-4 --form 80
    WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
  set_tests_properties(example_strike_py PROPERTIES LABELS unit ENVIRONMENT
    "PYTHONPATH=${CMAKE_BINARY_DIR}/python;MPLBACKEND=Agg")
endif()
if(RUBBLE_BUILD_TESTS)
  # The ParaView recipe of docs/paraview.md, headless (pvbatch under xvfb-run):
  # opt-in, `ctest -C viewers -L viewers`; skipped without ParaView
  # (scripts/deps --viewers installs it).
  add_test(NAME paraview_recipe CONFIGURATIONS viewers
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/viewers/paraview_recipe.py
      $<TARGET_FILE:rubble> ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/tests/paraview_recipe)
  set_tests_properties(paraview_recipe PROPERTIES LABELS viewers SKIP_RETURN_CODE 77
    TIMEOUT 1200 ENVIRONMENT "MPLBACKEND=Agg")
endif()
