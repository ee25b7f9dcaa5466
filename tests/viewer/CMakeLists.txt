# hanim-view's parts that run without a window (viewer/view/stream_clip.hpp) and the viewer
# core's scene playback (viewer/core).
if(TARGET hanim_view_stream)
  file(GLOB viewer_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
  add_executable(hanim_viewer_tests ${viewer_test_sources})
  target_link_libraries(hanim_viewer_tests PRIVATE hanim_view_stream hanim::viewer_core hanim::vrml
    hanim_test_support)
  gtest_discover_tests(hanim_viewer_tests PROPERTIES LABELS unit DISCOVERY_MODE PRE_TEST)
endif()

# The page in headless Chromium (label web).
add_subdirectory(web)

# `hanim serve --web-root` and `hanim pack --web` as a user runs them (a stand-in player folder,
# 127.0.0.1 only, every process bounded).
add_test(NAME viewer.cli.serve_web
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli/serve_web_test.py
          $<TARGET_FILE:hanim> ${PROJECT_SOURCE_DIR}/samples)
set_tests_properties(viewer.cli.serve_web PROPERTIES LABELS "app;net" TIMEOUT 120)
