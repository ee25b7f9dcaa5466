# cmake -DINPUT=shaders/mesh.vert -DOUTPUT=.../es/mesh.vert -P es_shader.cmake
# The GLSL ES 3.00 (WebGL 2) version of one desktop shader: shaders/ stays the only source.
# The desktop files are written in the subset both dialects share, so the rewrite is the first
# line alone:
#   #version 330 core   ->   #version 300 es
#                            precision highp float;
#                            precision highp int;
#                            precision highp sampler2D;
#                            #line 2
# ES has no default float precision in fragment shaders, and a uniform declared in both stages
# (background's u_mode) must have one precision in both: highp everywhere, which ES 3.0 requires
# of fragment shaders too, so the arithmetic is the desktop's. `#line 2` keeps compiler messages
# on the desktop file's line numbers. glslangValidator then checks the result (CMakeLists.txt).
file(READ ${INPUT} text)
set(desktop_version "#version 330 core\n")
string(LENGTH "${desktop_version}" version_length)
string(SUBSTRING "${text}" 0 ${version_length} first_line)
if(NOT first_line STREQUAL desktop_version)
  message(FATAL_ERROR "${INPUT}: the first line must be '#version 330 core' (es_shader.cmake)")
endif()
string(SUBSTRING "${text}" ${version_length} -1 body)
# What GLSL ES 3.00 lacks and glslang would not name as such in the generated file: a desktop
# shader must not use it (the pictures would differ between the two, or ES would fail late).
foreach(word noperspective "#extension" texture2D gl_FragColor double sampler1D "#version")
  string(FIND "${body}" "${word}" at)
  if(NOT at EQUAL -1)
    message(FATAL_ERROR "${INPUT} uses '${word}', which GLSL ES 3.00 lacks (es_shader.cmake)")
  endif()
endforeach()
set(out "#version 300 es\nprecision highp float;\nprecision highp int;\n")
string(APPEND out "precision highp sampler2D;\n#line 2\n${body}")
include(${CMAKE_CURRENT_LIST_DIR}/write_if_changed.cmake)
hanim_write_if_changed(${OUTPUT} "${out}")
