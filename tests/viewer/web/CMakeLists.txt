# Label web: the page in headless Chromium (Debian's chromium, installed by scripts/deps.sh).
# The DevTools driver the web tests use (cdp.py) and tests/render/png_tool.py's measures, each
# test under a minute; a missing chromium fails them (it is not a skip). See README.md here.
set(cdp_compare_env "")
if(TARGET hanim_render_iou AND TARGET hanim_render_compare)
  # png_tool.py's IoU and fraction against the C++ tools' on the goldens.
  set(cdp_compare_env IOU=$<TARGET_FILE:hanim_render_iou> COMPARE=$<TARGET_FILE:hanim_render_compare>)
endif()
foreach(t webgl console timeout throttle cleanup compare)
  add_test(NAME web.cdp_${t}
    COMMAND ${CMAKE_COMMAND} -E env ${cdp_compare_env}
            ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cdp_test.py ${t})
  set_tests_properties(web.cdp_${t} PROPERTIES LABELS web TIMEOUT 60)
endforeach()

# The web player (viewer/web): built by scripts/web.sh, served and drawn in headless Chromium.
include(${CMAKE_CURRENT_SOURCE_DIR}/player.cmake)

# web.scene (label web): a scene (a stream of three characters from `hanim serve --scene --world`)
# played by the page on samples/scene.wrl's three humanoids, each the one its info entry names, as
# a motion and as a stream, against hanim-view --headless's frames; the mapping's diagnostics shown
# in the element (web_scene_test.py). The same build directory: serial.
if(TARGET hanim-view AND TARGET hanim)
  add_test(NAME web.scene
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_LIST_DIR}/web_scene_test.py ${PROJECT_SOURCE_DIR}
            $<TARGET_FILE:hanim-view> $<TARGET_FILE:hanim> ${PROJECT_SOURCE_DIR}/build-web)
  set_tests_properties(web.scene PROPERTIES LABELS web TIMEOUT 1200 RUN_SERIAL TRUE)
endif()
