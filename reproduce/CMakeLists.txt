# reproduce/: the paper reproduction behind `rubble reproduce` (Huang et al.,
# "Force chains bias the dynamic response to impacts in rubble-pile
# asteroids"): the paper's cases run and analysed, the claims over
# realizations, the 1D-chain law, the figures, plots and movie, REPORT.md.
# A client of the engine and the renderer; cli/cmd_reproduce.cpp only parses
# the options and calls run_reproduction().
add_library(rubble_reproduce STATIC
  src/reproduction.cpp
  src/cases.cpp
  src/realizations.cpp
  src/chain1d.cpp
  src/figures.cpp
  src/draw.cpp
  src/maps.cpp
  src/plots.cpp
  src/report.cpp)
target_include_directories(rubble_reproduce PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(rubble_reproduce PUBLIC rubble_engine
  PRIVATE rubble_record_render rubble_render rubble_console rubble_options)
