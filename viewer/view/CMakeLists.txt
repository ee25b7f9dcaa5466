# hanim-view: a world in a GLFW window, or offscreen to PNG with --headless (OSMesa).
find_package(glfw3 3.3 REQUIRED)
add_executable(hanim-view main.cpp load.cpp headless.cpp window.cpp)
target_link_libraries(hanim-view PRIVATE hanim::render hanim::render_osmesa hanim::hanim
  hanim::vrml glfw hanim_warnings)
install(TARGETS hanim-view RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
