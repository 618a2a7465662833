# render/: off-screen renderer. Scene extraction (layers, plots, colour maps)
# is plain C++; gl_renderer.cpp is the one file that knows OSMesa/OpenGL;
# image.cpp and video.cpp write PNG (libpng) and H.264 MP4 (FFmpeg).
# The renderer does not depend on the engine: it only shares the header-only
# rubble::Error type from engine/include/rubble/error.hpp.
add_library(rubble_render STATIC
  src/colormap.cpp
  src/scene.cpp
  src/layers.cpp
  src/plot.cpp
  src/text.cpp
  src/image.cpp
  src/video.cpp
  src/gl_renderer.cpp)
target_include_directories(rubble_render PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/engine/include)
target_compile_definitions(rubble_render PRIVATE
  RUBBLE_FONT_PATH="/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf")
target_link_libraries(rubble_render
  PRIVATE rubble_options PkgConfig::OSMESA PkgConfig::FFMPEG PNG::PNG Freetype::Freetype)
add_library(rubble::render ALIAS rubble_render)
