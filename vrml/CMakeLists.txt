# hanim::vrml — VRML97 lexer, parser, node table (data), scene, writer, resolver.
add_library(hanim_vrml
  src/diagnostics.cpp
  src/types.cpp
  src/node_table.cpp
  src/node_types.cpp
  src/scene.cpp
  src/lexer.cpp
  src/input.cpp
  src/parser.cpp
  src/resolver.cpp
  src/writer.cpp
  src/instance.cpp
)
add_library(hanim::vrml ALIAS hanim_vrml)
set_target_properties(hanim_vrml PROPERTIES EXPORT_NAME vrml OUTPUT_NAME hanim_vrml)
target_include_directories(hanim_vrml PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(hanim_vrml PUBLIC hanim::core PRIVATE ZLIB::ZLIB $<BUILD_INTERFACE:hanim_warnings>)
install(TARGETS hanim_vrml EXPORT hanimTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/hanim DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
