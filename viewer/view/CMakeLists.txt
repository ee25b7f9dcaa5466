# hanim-view: a world in a GLFW window, or offscreen to PNG with --headless (OSMesa). Without
# GLFW 3.3 it is built headless-only (the window mode says so and exits 1).
find_package(glfw3 3.3 QUIET)
if(glfw3_FOUND)
  set(view_window window.cpp)
else()
  message(STATUS "hanim-view: GLFW 3.3 not found, building without window mode")
  set(view_window window_stub.cpp)
endif()
# The stream URL's per-frame update, a library of its own so that tests/viewer and tests/bench
# can drive it without a window or a network (not installed).
add_library(hanim_view_stream STATIC stream_clip.cpp)
target_include_directories(hanim_view_stream PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hanim_view_stream PUBLIC hanim::hanim hanim::stream hanim::net PRIVATE hanim_warnings)
add_executable(hanim-view main.cpp heap.cpp load.cpp motion.cpp world_run.cpp events.cpp navigate.cpp
  headless.cpp ${view_window})
target_link_libraries(hanim-view PRIVATE hanim_view_stream hanim::viewer_core hanim::render
  hanim::render_osmesa hanim::hanim hanim::stream hanim::net hanim::vrml hanim::runtime
  hanim_warnings CLI11::CLI11 $<$<BOOL:${glfw3_FOUND}>:glfw>)
# The option parsing shared with the `hanim` command (viewer/cli/options.hpp).
target_include_directories(hanim-view PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../cli)
install(TARGETS hanim-view RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
