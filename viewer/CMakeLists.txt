# Programs: the `hanim` command (subcommands parse, motion, ...) and hanim-view (view/), with the
# viewers' GL-free core (core/).
add_executable(hanim cli/main.cpp cli/parse_command.cpp cli/motion_command.cpp cli/eval_command.cpp
  cli/stream_commands.cpp cli/serve_command.cpp cli/play_command.cpp
  cli/pack_command.cpp cli/plan_command.cpp)
# Option parsing is CLI11 (Debian libcli11-dev), JSON output nlohmann-json (nlohmann-json3-dev),
# both header-only.
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
target_link_libraries(hanim PRIVATE hanim::vrml hanim::hanim hanim::stream hanim::net hanim_warnings
  CLI11::CLI11 nlohmann_json::nlohmann_json)
# `hanim serve` and `hanim pack --web` find the web player (build-web/) and the sample worlds in
# the checkout the binary was built from.
target_compile_definitions(hanim PRIVATE HANIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# `hanim pack --web` writes gzip copies of the player's files.
target_link_libraries(hanim PRIVATE ZLIB::ZLIB)
install(TARGETS hanim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(HANIM_BUILD_RENDERER AND TARGET hanim_render)
  add_subdirectory(core)  # hanim::viewer_core, which view/ and the web player (web/) share
  add_subdirectory(view)
endif()
