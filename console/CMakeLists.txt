# console/: what the `rubble` tool's commands share with the libraries they
# drive (render/record, reproduce/, bench/commands/): the one-line progress
# display of runs and renders, and the CLI11 checks of numeric options
# (header-only). No physics, no files.
add_library(rubble_console STATIC src/progress.cpp)
target_include_directories(rubble_console PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rubble_console PUBLIC CLI11::CLI11 PRIVATE rubble_options)
