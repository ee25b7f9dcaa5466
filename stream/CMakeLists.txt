# hanim::stream — clips as codec streams and back, the keyed encoder's search (tolerance and rate
# control), the recorder of played poses, the manifest, and the streaming client's logic behind a
# transport interface (client_core.hpp, transport.hpp): codec policy, with no sockets, files,
# threads or clocks. Depends on hanim::hanim and hanim::codec (which know nothing of each other)
# and nlohmann-json (header-only, private); not on curl, Boost or httplib, so anything that
# encodes or plays a stream builds without them (the web player with emscripten too).
file(GLOB stream_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(hanim_stream ${stream_sources})
add_library(hanim::stream ALIAS hanim_stream)
set_target_properties(hanim_stream PROPERTIES EXPORT_NAME stream OUTPUT_NAME hanim_stream)
target_include_directories(hanim_stream PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(hanim_stream PUBLIC hanim::hanim hanim::codec
  PRIVATE $<BUILD_INTERFACE:hanim_warnings>)
# The manifest is JSON through nlohmann-json (header-only, private).
find_package(nlohmann_json 3.10 REQUIRED)
target_link_libraries(hanim_stream PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
install(TARGETS hanim_stream EXPORT hanimTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/hanim DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
