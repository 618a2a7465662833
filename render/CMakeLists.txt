# render/: off-screen OpenGL (OSMesa) renderer, PNG and MP4 output, plots.
add_library(rubble_render STATIC
  src/png_io.cpp)
target_include_directories(rubble_render PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(rubble_render PUBLIC rubble_engine
  PRIVATE rubble_options PkgConfig::OSMESA PkgConfig::FFMPEG PNG::PNG Freetype::Freetype)
add_library(rubble::render ALIAS rubble_render)
