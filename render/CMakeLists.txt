# hanim::render — draws parsed VRML97 worlds with OpenGL 3.3 core. No window or context code:
# every GL call goes through a function table loaded from a caller-given get-proc-address, so one
# binary can drive an OSMesa context and a GLFW window (each with its own entry points).
# hanim::render_osmesa — a headless OSMesa context for the above (the only target that links
# libOSMesa).
find_library(HANIM_STB_LIBRARY NAMES stb)
find_package(PNG REQUIRED)
find_package(Threads REQUIRED)
find_path(HANIM_STB_INCLUDE_DIR NAMES stb_image.h PATH_SUFFIXES stb)
find_library(HANIM_OSMESA_LIBRARY NAMES OSMesa)
find_path(HANIM_OSMESA_INCLUDE_DIR NAMES GL/osmesa.h)
find_path(HANIM_GLCOREARB_INCLUDE_DIR NAMES GL/glcorearb.h)
# Text: glyph outlines by FreeType, fonts found through fontconfig (hanim::render only).
find_package(Freetype)
find_package(PkgConfig)
if(PkgConfig_FOUND)
  pkg_check_modules(HANIM_FONTCONFIG IMPORTED_TARGET fontconfig)
endif()
if(NOT FREETYPE_FOUND OR NOT HANIM_FONTCONFIG_FOUND)
  message(FATAL_ERROR "HANIM_BUILD_RENDERER=ON needs FreeType and fontconfig (Debian: libfreetype-dev "
    "libfontconfig-dev), or configure with -DHANIM_BUILD_RENDERER=OFF")
endif()
find_program(HANIM_GLSLANG_VALIDATOR NAMES glslangValidator)
foreach(dep HANIM_STB_LIBRARY HANIM_STB_INCLUDE_DIR HANIM_OSMESA_LIBRARY HANIM_OSMESA_INCLUDE_DIR
            HANIM_GLCOREARB_INCLUDE_DIR HANIM_GLSLANG_VALIDATOR)
  if(NOT ${dep})
    message(FATAL_ERROR "HANIM_BUILD_RENDERER=ON needs ${dep} (Debian: libstb-dev libosmesa6-dev libpng-dev "
      "libgl-dev glslang-tools), or configure with -DHANIM_BUILD_RENDERER=OFF")
  endif()
endforeach()

# Shaders: each is checked by glslangValidator (an invalid one fails the build) and embedded as a
# string literal, so binaries do not depend on the working directory.
set(shader_dir ${PROJECT_SOURCE_DIR}/shaders)
set(shader_files ${shader_dir}/mesh.vert ${shader_dir}/mesh.frag ${shader_dir}/lines.vert
                 ${shader_dir}/lines.frag ${shader_dir}/background.vert
                 ${shader_dir}/background.frag)
set(shader_stamps)
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/shaders)
foreach(shader ${shader_files})
  get_filename_component(shader_name ${shader} NAME)
  set(stamp ${CMAKE_CURRENT_BINARY_DIR}/shaders/${shader_name}.valid)
  add_custom_command(OUTPUT ${stamp}
    COMMAND ${HANIM_GLSLANG_VALIDATOR} ${shader}
    COMMAND ${CMAKE_COMMAND} -E touch ${stamp}
    DEPENDS ${shader}
    COMMENT "Validating shader ${shader_name}" VERBATIM)
  list(APPEND shader_stamps ${stamp})
endforeach()
set(embedded_shaders ${CMAKE_CURRENT_BINARY_DIR}/shaders/embedded_shaders.cpp)
string(REPLACE ";" "|" shader_list "${shader_files}")  # one argument through the shell
add_custom_command(OUTPUT ${embedded_shaders}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${embedded_shaders} "-DSHADERS=${shader_list}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_shaders.cmake
  DEPENDS ${shader_files} ${shader_stamps} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_shaders.cmake
  COMMENT "Embedding shaders" VERBATIM)

add_library(hanim_render
  src/status.cpp
  src/coverage.cpp
  src/image.cpp
  src/label_font.cpp
  src/bounds.cpp
  src/triangulate.cpp
  src/mesh.cpp
  src/primitives.cpp
  src/elevation_grid.cpp
  src/extrusion.cpp
  src/text.cpp
  src/text_outline.cpp
  src/world.cpp
  src/world_warnings.cpp
  src/world_update.cpp
  src/pick.cpp
  src/camera.cpp
  src/gl_loader.cpp
  src/renderer.cpp
  ${embedded_shaders}
)
add_library(hanim::render ALIAS hanim_render)
set_target_properties(hanim_render PROPERTIES EXPORT_NAME render OUTPUT_NAME hanim_render)
target_include_directories(hanim_render PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(hanim_render PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src
  ${HANIM_STB_INCLUDE_DIR} ${HANIM_GLCOREARB_INCLUDE_DIR})
# stb and png by plain name in the installed export, which then needs no find module for them.
target_link_libraries(hanim_render PUBLIC hanim::vrml hanim::hanim
  PRIVATE stb $<BUILD_INTERFACE:PNG::PNG> $<INSTALL_INTERFACE:png> $<BUILD_INTERFACE:Threads::Threads>
          $<BUILD_INTERFACE:Freetype::Freetype> $<INSTALL_INTERFACE:freetype>
          $<BUILD_INTERFACE:PkgConfig::HANIM_FONTCONFIG> $<INSTALL_INTERFACE:fontconfig>
          $<BUILD_INTERFACE:hanim_warnings>)
install(TARGETS hanim_render EXPORT hanimTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/hanim DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

add_library(hanim_render_osmesa src/osmesa_context.cpp)
add_library(hanim::render_osmesa ALIAS hanim_render_osmesa)
set_target_properties(hanim_render_osmesa PROPERTIES EXPORT_NAME render_osmesa
  OUTPUT_NAME hanim_render_osmesa)
target_include_directories(hanim_render_osmesa PRIVATE ${HANIM_OSMESA_INCLUDE_DIR})
target_link_libraries(hanim_render_osmesa PUBLIC hanim::render
  PRIVATE OSMesa $<BUILD_INTERFACE:hanim_warnings>)
install(TARGETS hanim_render_osmesa EXPORT hanimTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
