# hanim::render — draws parsed VRML97 worlds with OpenGL 3.3 core or OpenGL ES 3.0 / WebGL 2. No
# window or context code: every GL call goes through a function table loaded from a caller-given
# get-proc-address, so one binary can drive an OSMesa context and a GLFW window (each with its own
# entry points); under emscripten, render::webgl_proc_resolver() (webgl.hpp) fills it.
# hanim::render_osmesa — a headless OSMesa context for the above (the only target that links
# libOSMesa).
#
# Options for builds without the desktop-only libraries (docs/ARCHITECTURE.md, render/). Their
# defaults are ON natively and OFF under emscripten (EMSCRIPTEN set by its toolchain file), so a
# web build needs none of them on its command line:
#   HANIM_RENDER_TEXT         Text through FreeType + fontconfig. OFF: Text nodes are not drawn;
#                             each warns text-without-freetype. Defines HANIM_RENDER_HAS_TEXT=0|1.
#   HANIM_RENDER_FONTCONFIG   with HANIM_RENDER_TEXT: fonts found by fontconfig (ON natively). OFF
#                             (the web): the DejaVu files fontconfig would choose, by name, in
#                             HANIM_RENDER_FONT_DIR; FreeType is then a Freetype::Freetype target
#                             the including project made (viewer/web builds Debian's source).
#   HANIM_RENDER_LIBPNG       PNG encoding by libpng. OFF: by stb_image_write (compiled in), the
#                             same pixels in other bytes.
#   HANIM_RENDER_STB_LIBRARY  stb_image from Debian's libstb. OFF: its implementation is compiled
#                             into hanim_render from the headers (HANIM_STB_INCLUDE_DIR).
#   HANIM_RENDER_OSMESA       builds hanim_render_osmesa (and needs libOSMesa). The render tests
#                             and hanim-view link it: OFF is for builds without them (the web).
# glslangValidator (a host program) is always needed: it checks every shader at build time.
if(EMSCRIPTEN)
  set(hanim_render_native OFF)
else()
  set(hanim_render_native ON)
endif()
option(HANIM_RENDER_TEXT "Text nodes through FreeType and fontconfig" ${hanim_render_native})
option(HANIM_RENDER_FONTCONFIG "Text's fonts found by fontconfig (OFF: DejaVu by file name)"
  ${hanim_render_native})
set(HANIM_RENDER_FONT_DIR "/usr/share/fonts/truetype/dejavu" CACHE STRING
  "Where the DejaVu files are with HANIM_RENDER_FONTCONFIG=OFF")
option(HANIM_RENDER_LIBPNG "PNG encoding by libpng (OFF: stb_image_write)" ${hanim_render_native})
option(HANIM_RENDER_STB_LIBRARY "stb_image from libstb (OFF: compiled in)" ${hanim_render_native})
option(HANIM_RENDER_OSMESA "Build hanim_render_osmesa (libOSMesa)" ${hanim_render_native})

set(hanim_render_needs HANIM_STB_INCLUDE_DIR HANIM_GLSLANG_VALIDATOR)
find_path(HANIM_STB_INCLUDE_DIR NAMES stb_image.h PATH_SUFFIXES stb)
if(NOT HANIM_STB_INCLUDE_DIR AND CMAKE_CROSSCOMPILING)
  # Header-only use: the host's Debian headers serve a cross build (emscripten's sysroot has none).
  find_path(HANIM_STB_INCLUDE_DIR NAMES stb_image.h PATHS /usr/include PATH_SUFFIXES stb
            NO_CMAKE_FIND_ROOT_PATH)
endif()
if(HANIM_RENDER_STB_LIBRARY)
  find_library(HANIM_STB_LIBRARY NAMES stb)
  list(APPEND hanim_render_needs HANIM_STB_LIBRARY)
endif()
if(HANIM_RENDER_LIBPNG)
  find_package(PNG REQUIRED)
endif()
find_package(Threads REQUIRED)
if(HANIM_RENDER_OSMESA)
  find_library(HANIM_OSMESA_LIBRARY NAMES OSMesa)
  find_path(HANIM_OSMESA_INCLUDE_DIR NAMES GL/osmesa.h)
  list(APPEND hanim_render_needs HANIM_OSMESA_LIBRARY HANIM_OSMESA_INCLUDE_DIR)
endif()
if(NOT EMSCRIPTEN)  # emscripten's own GLES3/gl3.h declares the ES entry points (gl_loader.hpp)
  find_path(HANIM_GLCOREARB_INCLUDE_DIR NAMES GL/glcorearb.h)
  list(APPEND hanim_render_needs HANIM_GLCOREARB_INCLUDE_DIR)
endif()
if(HANIM_RENDER_TEXT)
  # Text: glyph outlines by FreeType, fonts found through fontconfig (hanim::render only).
  if(TARGET Freetype::Freetype)
    set(FREETYPE_FOUND TRUE)  # made by the including project (viewer/web)
  else()
    find_package(Freetype)
  endif()
  if(HANIM_RENDER_FONTCONFIG)
    find_package(PkgConfig)
    if(PkgConfig_FOUND)
      pkg_check_modules(HANIM_FONTCONFIG IMPORTED_TARGET fontconfig)
    endif()
  else()
    set(HANIM_FONTCONFIG_FOUND TRUE)  # not used
  endif()
  if(NOT FREETYPE_FOUND OR NOT HANIM_FONTCONFIG_FOUND)
    message(FATAL_ERROR "HANIM_RENDER_TEXT=ON needs FreeType and fontconfig (Debian: "
      "libfreetype-dev libfontconfig-dev), or configure with -DHANIM_RENDER_TEXT=OFF")
  endif()
endif()
find_program(HANIM_GLSLANG_VALIDATOR NAMES glslangValidator)
foreach(dep ${hanim_render_needs})
  if(NOT ${dep})
    message(FATAL_ERROR "HANIM_BUILD_RENDERER=ON needs ${dep} (Debian: libstb-dev libosmesa6-dev libpng-dev "
      "libgl-dev glslang-tools), or configure with -DHANIM_BUILD_RENDERER=OFF")
  endif()
endforeach()

# Shaders: each is checked by glslangValidator (an invalid one fails the build) and embedded as a
# string literal, so binaries do not depend on the working directory. Each also has a GLSL ES
# 3.00 version for ES / WebGL 2 contexts, generated from it (cmake/es_shader.cmake: shaders/ is
# the only source) and checked by glslangValidator too, each program's two stages linked (-l:
# ES also needs a uniform's precision to agree between them). The renderer picks the dialect
# from the context's GL_VERSION at run time.
set(shader_dir ${PROJECT_SOURCE_DIR}/shaders)
set(shader_programs mesh lines background)
set(shader_files)
foreach(program ${shader_programs})
  list(APPEND shader_files ${shader_dir}/${program}.vert ${shader_dir}/${program}.frag)
endforeach()
set(shader_stamps)
set(es_dir ${CMAKE_CURRENT_BINARY_DIR}/shaders/es)
file(MAKE_DIRECTORY ${es_dir})
set(es_shader_files)
foreach(shader ${shader_files})
  get_filename_component(shader_name ${shader} NAME)
  set(stamp ${CMAKE_CURRENT_BINARY_DIR}/shaders/${shader_name}.valid)
  add_custom_command(OUTPUT ${stamp}
    COMMAND ${HANIM_GLSLANG_VALIDATOR} ${shader}
    COMMAND ${CMAKE_COMMAND} -E touch ${stamp}
    DEPENDS ${shader}
    COMMENT "Validating shader ${shader_name}" VERBATIM)
  list(APPEND shader_stamps ${stamp})
  add_custom_command(OUTPUT ${es_dir}/${shader_name}
    COMMAND ${CMAKE_COMMAND} -DINPUT=${shader} -DOUTPUT=${es_dir}/${shader_name}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/es_shader.cmake
    DEPENDS ${shader} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/es_shader.cmake
            ${CMAKE_CURRENT_SOURCE_DIR}/cmake/write_if_changed.cmake
    COMMENT "Generating the GLSL ES 3.00 ${shader_name}" VERBATIM)
  list(APPEND es_shader_files ${es_dir}/${shader_name})
endforeach()
# mesh's variants (its HANIM_* macros, renderer.cpp's kMeshMacros): every one of the 16 is linked.
set(mesh_variant_checks)
foreach(skinned 0 1)
  foreach(point_lights 0 1)
    foreach(fog 0 1)
      foreach(texture 0 1)
        list(APPEND mesh_variant_checks COMMAND ${HANIM_GLSLANG_VALIDATOR} -l
             -DHANIM_SKINNED=${skinned} -DHANIM_POINT_LIGHTS=${point_lights} -DHANIM_FOG=${fog}
             -DHANIM_TEXTURE=${texture} ${es_dir}/mesh.vert ${es_dir}/mesh.frag)
      endforeach()
    endforeach()
  endforeach()
endforeach()
foreach(program ${shader_programs})
  set(stamp ${es_dir}/${program}.linked)
  set(variant_checks)
  if(program STREQUAL "mesh")
    set(variant_checks ${mesh_variant_checks})
  endif()
  add_custom_command(OUTPUT ${stamp}
    COMMAND ${HANIM_GLSLANG_VALIDATOR} -l ${es_dir}/${program}.vert ${es_dir}/${program}.frag
    ${variant_checks}
    COMMAND ${CMAKE_COMMAND} -E touch ${stamp}
    DEPENDS ${es_dir}/${program}.vert ${es_dir}/${program}.frag
    COMMENT "Validating the GLSL ES 3.00 ${program} program" VERBATIM)
  list(APPEND shader_stamps ${stamp})
endforeach()
set(embedded_shaders ${CMAKE_CURRENT_BINARY_DIR}/shaders/embedded_shaders.cpp)
string(REPLACE ";" "|" shader_list "${shader_files}")  # one argument through the shell
add_custom_command(OUTPUT ${embedded_shaders}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${embedded_shaders} "-DSHADERS=${shader_list}"
          -DES_DIR=${es_dir} -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_shaders.cmake
  DEPENDS ${shader_files} ${es_shader_files} ${shader_stamps}
          ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_shaders.cmake
          ${CMAKE_CURRENT_SOURCE_DIR}/cmake/write_if_changed.cmake
  COMMENT "Embedding shaders" VERBATIM)

set(hanim_render_platform_sources)
if(HANIM_RENDER_TEXT)
  list(APPEND hanim_render_platform_sources src/text.cpp)
else()
  list(APPEND hanim_render_platform_sources src/text_none.cpp)  # Text warns, draws nothing
endif()
if(EMSCRIPTEN)
  list(APPEND hanim_render_platform_sources src/webgl.cpp)  # webgl_proc_resolver()
endif()
add_library(hanim_render
  ${hanim_render_platform_sources}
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
# Public: a caller can tell whether Text is drawn (text.hpp).
target_compile_definitions(hanim_render
  PUBLIC HANIM_RENDER_HAS_TEXT=$<BOOL:${HANIM_RENDER_TEXT}>
  PRIVATE HANIM_RENDER_LIBPNG=$<BOOL:${HANIM_RENDER_LIBPNG}>
          HANIM_RENDER_FONTCONFIG=$<BOOL:${HANIM_RENDER_FONTCONFIG}>
          "HANIM_RENDER_FONT_DIR=\"${HANIM_RENDER_FONT_DIR}\""
          HANIM_RENDER_STB_IMPLEMENTATION=$<NOT:$<BOOL:${HANIM_RENDER_STB_LIBRARY}>>)
# stb, png, freetype and fontconfig by plain name in the installed export, which then needs no
# find module for them.
target_link_libraries(hanim_render PUBLIC hanim::vrml hanim::hanim
  PRIVATE $<BUILD_INTERFACE:Threads::Threads> $<BUILD_INTERFACE:hanim_warnings>)
if(HANIM_RENDER_STB_LIBRARY)
  target_link_libraries(hanim_render PRIVATE stb)
endif()
if(HANIM_RENDER_LIBPNG)
  target_link_libraries(hanim_render PRIVATE $<BUILD_INTERFACE:PNG::PNG> $<INSTALL_INTERFACE:png>)
endif()
if(HANIM_RENDER_TEXT)
  target_link_libraries(hanim_render PRIVATE
    $<BUILD_INTERFACE:Freetype::Freetype> $<INSTALL_INTERFACE:freetype>)
  if(HANIM_RENDER_FONTCONFIG)
    target_link_libraries(hanim_render PRIVATE
      $<BUILD_INTERFACE:PkgConfig::HANIM_FONTCONFIG> $<INSTALL_INTERFACE:fontconfig>)
  endif()
endif()
install(TARGETS hanim_render EXPORT hanimTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/hanim DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

if(HANIM_RENDER_OSMESA)
  add_library(hanim_render_osmesa src/osmesa_context.cpp)
  add_library(hanim::render_osmesa ALIAS hanim_render_osmesa)
  set_target_properties(hanim_render_osmesa PROPERTIES EXPORT_NAME render_osmesa
    OUTPUT_NAME hanim_render_osmesa)
  target_include_directories(hanim_render_osmesa PRIVATE ${HANIM_OSMESA_INCLUDE_DIR})
  target_link_libraries(hanim_render_osmesa PUBLIC hanim::render
    PRIVATE OSMesa $<BUILD_INTERFACE:hanim_warnings>)
  install(TARGETS hanim_render_osmesa EXPORT hanimTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
endif()
