# hanim-view's parts that run without a window (viewer/view/stream_clip.hpp).
if(TARGET hanim_view_stream)
  file(GLOB viewer_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
  add_executable(hanim_viewer_tests ${viewer_test_sources})
  target_link_libraries(hanim_viewer_tests PRIVATE hanim_view_stream hanim::vrml hanim_test_support)
  gtest_discover_tests(hanim_viewer_tests PROPERTIES LABELS unit DISCOVERY_MODE PRE_TEST)
endif()

# The web player (tests/viewer/web/): built, served and drawn in headless Chromium.
include(${CMAKE_CURRENT_SOURCE_DIR}/web/player.cmake)
