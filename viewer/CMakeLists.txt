# Programs: the `hanim` command (subcommands parse, ...). The renderer and hanim-view come later.
add_executable(hanim cli/main.cpp cli/parse_command.cpp cli/motion_command.cpp cli/json.cpp)
target_link_libraries(hanim PRIVATE hanim::vrml hanim::hanim hanim_warnings)
install(TARGETS hanim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(HANIM_BUILD_RENDERER)
  add_subdirectory(view)
endif()
