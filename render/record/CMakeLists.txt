# render/record/: a record (or a run as it steps) drawn with the renderer:
# the frames of `rubble render`, `rubble run`'s [[render]] tables, the
# reproduction's movie and the Python module's render_frame(). A library of
# its own because it reads the engine's records and analysis, which the
# renderer itself never sees (render/ depends on no engine library).
add_library(rubble_record_render STATIC src/record_render.cpp)
target_include_directories(rubble_record_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rubble_record_render PUBLIC rubble_engine rubble_render
  PRIVATE rubble_console rubble_options)
