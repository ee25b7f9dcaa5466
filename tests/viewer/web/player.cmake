# web.player (label web): the web player built by scripts/web.sh, served on 127.0.0.1 and drawn in
# headless Chromium, against hanim-view --headless's frames (web_player_test.py says what it
# checks). Its build directory is build-web of the checkout, kept between runs so the emscripten
# build is incremental (a cold one is most of this test's time: docs/PERFORMANCE.md).
find_package(Python3 COMPONENTS Interpreter REQUIRED)
if(TARGET hanim-view AND TARGET hanim_render_iou AND TARGET hanim_render_compare)
  add_test(NAME web.player
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_LIST_DIR}/web_player_test.py ${PROJECT_SOURCE_DIR}
            $<TARGET_FILE:hanim-view> $<TARGET_FILE:hanim_render_iou>
            $<TARGET_FILE:hanim_render_compare> $<TARGET_FILE:hanim> ${PROJECT_SOURCE_DIR}/build-web)
  set_tests_properties(web.player PROPERTIES LABELS web TIMEOUT 3000 RUN_SERIAL TRUE)
endif()

# web.playback (label web): the end of a stream (loop, or hold with loop="off"; a live stream's
# Hanim-Stream-Ended) and the representation menu's switch, in headless Chromium
# (web_playback_test.py says what it checks). The same build directory as web.player: serial.
if(TARGET hanim)
  add_test(NAME web.playback
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_LIST_DIR}/web_playback_test.py ${PROJECT_SOURCE_DIR}
            $<TARGET_FILE:hanim> ${PROJECT_SOURCE_DIR}/build-web)
  set_tests_properties(web.playback PROPERTIES LABELS web TIMEOUT 1200 RUN_SERIAL TRUE)
endif()

# web.text (label web): Text drawn by the page (FreeType from Debian's source, DejaVu fonts)
# against the desktop's goldens (web_text_test.py). The same build directory: serial.
add_test(NAME web.text
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_LIST_DIR}/web_text_test.py ${PROJECT_SOURCE_DIR}
          ${PROJECT_SOURCE_DIR}/build-web)
set_tests_properties(web.text PROPERTIES LABELS web TIMEOUT 1200 RUN_SERIAL TRUE)

# web.script (label web): a world's VRML Scripts in the page's own JavaScript engine (the scripts
# attribute) against the desktop's goldens, a Script's exception as its diagnostic, and the
# sandboxed engine's CPU limit under a slowed CPU (web_script_test.py). The same build directory: serial.
add_test(NAME web.script
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_LIST_DIR}/web_script_test.py ${PROJECT_SOURCE_DIR}
          ${PROJECT_SOURCE_DIR}/build-web)
set_tests_properties(web.script PROPERTIES LABELS web TIMEOUT 1200 RUN_SERIAL TRUE)
