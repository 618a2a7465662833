# render/: off-screen renderer. Scene extraction (layers, plots, colour maps)
# is plain C++; gl_renderer.cpp is the one file that knows OSMesa/OpenGL;
# image.cpp and video.cpp write PNG (libpng) and H.264 MP4 (FFmpeg).
# The renderer does not depend on the engine: it only shares the header-only
# rubble::Error type and the layer table (engine/include/rubble/error.hpp,
# layer_table.hpp).
add_library(rubble_render STATIC
  src/colormap.cpp
  src/scene.cpp
  src/layers.cpp
  src/plot.cpp
  src/text.cpp
  src/image.cpp
  src/video.cpp
  src/gl_renderer.cpp
  src/frame_pipeline.cpp
  src/ffmpeg_api.cpp)
# engine/include is public for the header-only types the renderer shares
# (rubble/error.hpp, rubble/layer_table.hpp), nothing else of the engine.
target_include_directories(rubble_render PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/engine/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_definitions(rubble_render PRIVATE
  RUBBLE_FONT_PATH="/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf")
# libyuv: RGBA -> yuv420p for the movie (Debian's libyuv-dev has no
# pkg-config file or CMake package).
find_path(LIBYUV_INCLUDE_DIR libyuv/convert.h REQUIRED)
find_library(LIBYUV_LIBRARY yuv REQUIRED)
target_include_directories(rubble_render PRIVATE ${LIBYUV_INCLUDE_DIR})
target_link_libraries(rubble_render
  PRIVATE rubble_options PkgConfig::OSMESA PNG::PNG Freetype::Freetype Threads::Threads ${CMAKE_DL_LIBS}
  ${LIBYUV_LIBRARY})
# FFmpeg's headers only: its libraries are loaded on the first movie
# (src/ffmpeg_api.hpp says why).
target_include_directories(rubble_render PRIVATE
  $<TARGET_PROPERTY:PkgConfig::FFMPEG,INTERFACE_INCLUDE_DIRECTORIES>)
target_compile_options(rubble_render PRIVATE
  $<TARGET_PROPERTY:PkgConfig::FFMPEG,INTERFACE_COMPILE_OPTIONS>)
add_library(rubble::render ALIAS rubble_render)

# A record drawn with the renderer (needs the engine): render/record/.
add_subdirectory(record)

# Installed with the engine's package (rubble_dev): the static library, its
# headers <rubble/render/*.hpp>, and rubbleRenderTargets.cmake, which
# rubbleConfig.cmake loads after finding the renderer's own dependencies.
include(GNUInstallDirs)
set_target_properties(rubble_render PROPERTIES EXPORT_NAME render)
install(TARGETS rubble_render EXPORT rubbleRenderTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT rubble_dev
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/rubble/render DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/rubble
  COMPONENT rubble_dev FILES_MATCHING PATTERN "*.hpp")
install(EXPORT rubbleRenderTargets NAMESPACE rubble:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/rubble
  COMPONENT rubble_dev)
