# hanim::runtime — the VRML97 runtime beside vrml: field values, ROUTEs and the event cascade,
# TimeSensors on a caller-driven clock, the interpolators. Depends on vrml (and GLM) only: no GL,
# no window, no clock.
find_package(glm REQUIRED)
add_library(hanim_runtime src/runtime.cpp src/interpolate.cpp)
add_library(hanim::runtime ALIAS hanim_runtime)
set_target_properties(hanim_runtime PROPERTIES EXPORT_NAME runtime OUTPUT_NAME hanim_runtime)
target_include_directories(hanim_runtime PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(hanim_runtime PUBLIC hanim::vrml PRIVATE glm::glm
  $<BUILD_INTERFACE:hanim_warnings>)
install(TARGETS hanim_runtime EXPORT hanimTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/hanim DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
