# hanim::codec — pure motion stream codec: bytes in, frames out; no files, sockets or clocks.
file(GLOB codec_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(hanim_codec ${codec_sources})
add_library(hanim::codec ALIAS hanim_codec)
set_target_properties(hanim_codec PROPERTIES EXPORT_NAME codec OUTPUT_NAME hanim_codec)
target_include_directories(hanim_codec PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(hanim_codec PUBLIC hanim::core PRIVATE $<BUILD_INTERFACE:hanim_warnings>)
install(TARGETS hanim_codec EXPORT hanimTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/hanim DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
