# Programs: the `hanim` command (subcommands parse, motion, ...) and hanim-view (view/).
add_executable(hanim cli/main.cpp cli/parse_command.cpp cli/motion_command.cpp cli/eval_command.cpp
  cli/stream_commands.cpp cli/json.cpp cli/serve_command.cpp cli/play_command.cpp
  cli/pack_command.cpp)
target_link_libraries(hanim PRIVATE hanim::vrml hanim::hanim hanim::stream hanim::net hanim_warnings)
install(TARGETS hanim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(HANIM_BUILD_RENDERER AND TARGET hanim_render)
  add_subdirectory(view)
endif()
