# hanim::render for WebGL 2. When render/CMakeLists.txt builds for emscripten itself (the webgl
# work: GLSL ES 3.00 shaders generated from shaders/, no libpng/FreeType/fontconfig/OSMesa), it is
# used as it is. Until then, a stand-in target is made here from the same sources, with the
# shaders' first line turned into GLSL ES 3.00 and the few host-only parts (PNG writing, Text's
# FreeType glyphs) stubbed in this build only.
file(READ ${HANIM_ROOT}/render/CMakeLists.txt render_cmake)
if(render_cmake MATCHES "EMSCRIPTEN")
  set(HANIM_WEB_RENDER_FROM "render/CMakeLists.txt")
  # render finds shaders/ through PROJECT_SOURCE_DIR, the checkout's top in the main build.
  set(web_project_source ${PROJECT_SOURCE_DIR})
  set(PROJECT_SOURCE_DIR ${HANIM_ROOT})
  add_subdirectory(${HANIM_ROOT}/render render)
  set(PROJECT_SOURCE_DIR ${web_project_source})
  return()
endif()
set(HANIM_WEB_RENDER_FROM "viewer/web's stand-in (render has no web build yet)")

set(render_src ${HANIM_ROOT}/render/src)
set(stand_in ${CMAKE_BINARY_DIR}/render-stand-in)
file(MAKE_DIRECTORY ${stand_in}/GL ${stand_in}/shaders)
file(COPY_FILE /usr/include/GL/glcorearb.h ${stand_in}/GL/glcorearb.h ONLY_IF_DIFFERENT)
# WebGL 2 is OpenGL ES 3.0: the desktop renderer asks for 3.3.
file(READ ${render_src}/renderer.cpp renderer_cpp)
string(REPLACE "info.major * 10 + info.minor < 33" "info.major * 10 + info.minor < 30"
  renderer_cpp "${renderer_cpp}")
file(WRITE ${stand_in}/renderer.cpp.new "${renderer_cpp}")
file(COPY_FILE ${stand_in}/renderer.cpp.new ${stand_in}/renderer.cpp ONLY_IF_DIFFERENT)
set(es_shaders)
foreach(name mesh.vert mesh.frag lines.vert lines.frag background.vert background.frag)
  file(READ ${HANIM_ROOT}/shaders/${name} text)
  string(REPLACE "#version 330 core" "#version 300 es\nprecision highp float;\nprecision highp int;"
    text "${text}")
  file(WRITE ${stand_in}/shaders/${name}.new "${text}")
  file(COPY_FILE ${stand_in}/shaders/${name}.new ${stand_in}/shaders/${name} ONLY_IF_DIFFERENT)
  list(APPEND es_shaders ${stand_in}/shaders/${name})
endforeach()
string(REPLACE ";" "|" shader_list "${es_shaders}")
add_custom_command(OUTPUT ${stand_in}/embedded_shaders.cpp
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${stand_in}/embedded_shaders.cpp "-DSHADERS=${shader_list}"
          -P ${HANIM_ROOT}/render/cmake/embed_shaders.cmake
  DEPENDS ${es_shaders} ${HANIM_ROOT}/render/cmake/embed_shaders.cmake VERBATIM)

set(sources status coverage image label_font bounds triangulate mesh primitives elevation_grid
  extrusion world world_warnings world_update pick camera gl_loader)
list(TRANSFORM sources PREPEND ${render_src}/)
list(TRANSFORM sources APPEND .cpp)
add_library(hanim_render STATIC ${sources} ${stand_in}/renderer.cpp ${stand_in}/embedded_shaders.cpp
  ${CMAKE_CURRENT_LIST_DIR}/../src/shim/render_stubs.cpp)
add_library(hanim::render ALIAS hanim_render)
target_include_directories(hanim_render PUBLIC ${HANIM_ROOT}/render/include)
target_include_directories(hanim_render PRIVATE ${render_src} ${stand_in} /usr/include/stb
  ${CMAKE_CURRENT_LIST_DIR}/../src/shim/png)
target_link_libraries(hanim_render PUBLIC hanim::vrml hanim::hanim PRIVATE hanim_warnings)
