# cli/: the `rubble` command-line tool, a client of the public API: one file
# per command (options, a call into a library, the printout).
add_executable(rubble
  main.cpp
  cmd_run.cpp
  cmd_analyze.cpp
  cmd_collide.cpp
  cmd_form.cpp
  cmd_render.cpp
  cmd_export.cpp
  cmd_bench.cpp
  cmd_reproduce.cpp)
target_compile_definitions(rubble PRIVATE RUBBLE_VERSION="${PROJECT_VERSION}")
target_link_libraries(rubble PRIVATE rubble_engine rubble_render rubble_record_render rubble_console
  rubble_options CLI11::CLI11)
# cmd_bench.cpp: `rubble bench`, whose subcommands live with the benchmarks (bench/commands/).
target_link_libraries(rubble PRIVATE rubble_bench_commands)
# cmd_reproduce.cpp: `rubble reproduce`, the options of the paper reproduction (reproduce/).
target_link_libraries(rubble PRIVATE rubble_reproduce)
# cmd_sweep.cpp: `rubble sweep` (ensembles and parameter sweeps, see cli/sweep.hpp).
target_sources(rubble PRIVATE cmd_sweep.cpp sweep_task.cpp sweep_schedule.cpp sweep_mpi.cpp
  sweep_summary.cpp)
target_link_libraries(rubble PRIVATE PkgConfig::TOMLPP)
# MPI (optional): `mpirun -n K rubble sweep` spreads the cases over K ranks.
# On when found (Debian: libopenmpi-dev); -DRUBBLE_MPI=OFF builds without.
option(RUBBLE_MPI "Build rubble sweep with MPI when an MPI library is found" ON)
if(RUBBLE_MPI)
  find_package(MPI COMPONENTS C)
  if(MPI_C_FOUND)
    target_compile_definitions(rubble PRIVATE RUBBLE_HAVE_MPI=1)
    target_link_libraries(rubble PRIVATE MPI::MPI_C)
    message(STATUS "rubble sweep: MPI ${MPI_C_VERSION} (${MPI_C_LIBRARIES})")
  else()
    message(STATUS "rubble sweep: no MPI found, local worker processes only")
  endif()
endif()

# `cmake --install` puts the tool in <prefix>/bin (component rubble_tool).
install(TARGETS rubble RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT rubble_tool)
