# hanim::hanim — H-Anim humanoids on top of parsed VRML97 scenes.
find_package(glm REQUIRED)
file(GLOB hanim_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(hanim_hanim ${hanim_sources})
add_library(hanim::hanim ALIAS hanim_hanim)
set_target_properties(hanim_hanim PROPERTIES EXPORT_NAME hanim OUTPUT_NAME hanim_hanim)
target_include_directories(hanim_hanim PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(hanim_hanim PUBLIC hanim::vrml glm::glm PRIVATE $<BUILD_INTERFACE:hanim_warnings>)
# GLM (Debian libglm-dev, header-only) is in the public headers (math.hpp). A default GLM vector
# is zero and a default quaternion or matrix the identity for every user of hanim (the code
# relies on it; one setting across all translation units).
target_compile_definitions(hanim_hanim PUBLIC GLM_FORCE_CTOR_INIT)
install(TARGETS hanim_hanim EXPORT hanimTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/hanim DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
