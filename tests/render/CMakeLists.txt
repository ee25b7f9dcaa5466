# hanim::render: CPU geometry and world tests, headless GL tests through OSMesa with golden
# images in tests/golden/ (HANIM_UPDATE_GOLDEN=1 rewrites them; see render_test_util.hpp), the
# corpus humanoids, and hanim-view as a user runs it (headless, and in a window under xvfb-run).
set(render_test_defs
  HANIM_GOLDEN_DIR="${PROJECT_SOURCE_DIR}/tests/golden"
  HANIM_RENDER_TEST_OUTPUT="${CMAKE_CURRENT_BINARY_DIR}/output")

file(GLOB render_unit_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
list(FILTER render_unit_sources EXCLUDE REGEX "corpus_|gles_")
add_executable(hanim_render_tests ${render_unit_sources})
target_link_libraries(hanim_render_tests PRIVATE hanim::render hanim::render_osmesa hanim::hanim
  hanim::runtime hanim_test_support)
# es_shaders_test.cpp reads the embedded shader table (render/src/shaders.hpp) and runs glslang.
target_include_directories(hanim_render_tests PRIVATE ${PROJECT_SOURCE_DIR}/render/src)
target_compile_definitions(hanim_render_tests PRIVATE ${render_test_defs}
  HANIM_GLSLANG_VALIDATOR="${HANIM_GLSLANG_VALIDATOR}")
gtest_discover_tests(hanim_render_tests PROPERTIES LABELS unit DISCOVERY_MODE PRE_TEST)

# The renderer on an OpenGL ES 3.0 context (EGL surfaceless on Mesa: the GLSL ES shaders that
# WebGL 2 runs) against the desktop goldens. Its own binary: EGL, not OSMesa.
find_package(OpenGL REQUIRED COMPONENTS EGL)
add_executable(hanim_render_gles_tests gles_render_test.cpp)
target_link_libraries(hanim_render_gles_tests PRIVATE hanim::render hanim::hanim OpenGL::EGL
  hanim_test_support)
target_compile_definitions(hanim_render_gles_tests PRIVATE ${render_test_defs})
# Under scripts/sanitize.sh without LeakSanitizer: Mesa's EGL keeps its llvmpipe threads until
# exit, and LSan's tracer, stopping them for the leak check, crashed at random there once in CI
# ("Tracer caught signal 11", the test itself passed). ASan and UBSan still check every test; the
# render code's leaks are checked by hanim_render_tests, which shares it. Ignored unsanitized.
gtest_discover_tests(hanim_render_gles_tests PROPERTIES LABELS unit
  ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=0:strict_string_checks=1"
  DISCOVERY_MODE PRE_TEST)

file(GLOB render_corpus_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/corpus_*_test.cpp)
add_executable(hanim_render_corpus_tests ${render_corpus_sources})
target_link_libraries(hanim_render_corpus_tests PRIVATE hanim::render hanim::render_osmesa
  hanim::hanim hanim::runtime hanim_test_support)
target_compile_definitions(hanim_render_corpus_tests PRIVATE ${render_test_defs})
gtest_discover_tests(hanim_render_corpus_tests PROPERTIES LABELS corpus
  DISCOVERY_MODE PRE_TEST)

# Not a test: the view3dscene agreement table of docs/PERFORMANCE.md (scripts/peer_table.sh).
add_executable(hanim_render_peer_table peer_table_tool.cpp)
target_link_libraries(hanim_render_peer_table PRIVATE hanim::render hanim::render_osmesa
  hanim_test_support)
target_compile_definitions(hanim_render_peer_table PRIVATE ${render_test_defs})

# Not a test: the silhouette IoU of two PNGs, for scripts/time_table.sh.
add_executable(hanim_render_iou iou_tool.cpp)
target_link_libraries(hanim_render_iou PRIVATE hanim::render hanim_warnings)

add_executable(hanim_render_compare compare_images_tool.cpp)
target_link_libraries(hanim_render_compare PRIVATE hanim::render hanim_warnings)

set(view_test_env VIEW=$<TARGET_FILE:hanim-view> COMPARE=$<TARGET_FILE:hanim_render_compare>
  HANIM=$<TARGET_FILE:hanim>
  SAMPLES=${PROJECT_SOURCE_DIR}/samples GOLDEN=${PROJECT_SOURCE_DIR}/tests/golden
  DATA=${CMAKE_CURRENT_SOURCE_DIR}/data)
add_test(NAME app.hanim_view
  COMMAND ${CMAKE_COMMAND} -E env ${view_test_env} bash ${CMAKE_CURRENT_SOURCE_DIR}/hanim_view_test.sh)
set_tests_properties(app.hanim_view PROPERTIES LABELS app)
add_test(NAME app.hanim_view_scene
  COMMAND ${CMAKE_COMMAND} -E env ${view_test_env} bash ${CMAKE_CURRENT_SOURCE_DIR}/hanim_view_scene_test.sh)
set_tests_properties(app.hanim_view_scene PROPERTIES LABELS app)
add_test(NAME app.hanim_view_events
  COMMAND ${CMAKE_COMMAND} -E env ${view_test_env} IOU=$<TARGET_FILE:hanim_render_iou>
          bash ${CMAKE_CURRENT_SOURCE_DIR}/hanim_view_events_test.sh)
set_tests_properties(app.hanim_view_events PROPERTIES LABELS app)
add_test(NAME app.hanim_view_stream_events
  COMMAND ${CMAKE_COMMAND} -E env ${view_test_env}
          bash ${CMAKE_CURRENT_SOURCE_DIR}/hanim_view_stream_events_test.sh)
set_tests_properties(app.hanim_view_stream_events PROPERTIES LABELS app)
add_test(NAME app.hanim_view_navigation
  COMMAND ${CMAKE_COMMAND} -E env ${view_test_env}
          bash ${CMAKE_CURRENT_SOURCE_DIR}/hanim_view_navigation_test.sh)
set_tests_properties(app.hanim_view_navigation PROPERTIES LABELS app)
# surprise.wrl's SphereSensors dragged by --events, on stand-ins for its missing body parts.
add_test(NAME app.hanim_view_surprise
  COMMAND ${CMAKE_COMMAND} -E env ${view_test_env}
          bash ${CMAKE_CURRENT_SOURCE_DIR}/hanim_view_surprise_test.sh)
set_tests_properties(app.hanim_view_surprise PROPERTIES LABELS corpus SKIP_RETURN_CODE 77)
add_test(NAME app.hanim_view_window
  COMMAND ${CMAKE_COMMAND} -E env ${view_test_env}
          bash ${CMAKE_CURRENT_SOURCE_DIR}/hanim_view_window_test.sh)
set_tests_properties(app.hanim_view_window PROPERTIES LABELS app SKIP_RETURN_CODE 77)
