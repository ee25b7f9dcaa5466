# The web player (issue 16): the project's libraries compiled by emscripten into hanim-player.js
# + .wasm, with the hand-written element and page. A CMake project of its own, configured by
# scripts/web.sh:  emcmake cmake -S viewer/web -B build-web -G Ninja -DCMAKE_BUILD_TYPE=Release
# Everything lands in the build directory, which is the web root (`hanim serve --web-root`).
cmake_minimum_required(VERSION 3.25)
project(hanim_web VERSION 0.1.0 LANGUAGES C CXX)

if(NOT EMSCRIPTEN)
  message(FATAL_ERROR "viewer/web is built by emscripten: run scripts/web.sh "
    "(emcmake cmake -S viewer/web -B build-web ...)")
endif()

option(HANIM_WERROR "Treat compiler warnings as errors in the libraries too" OFF)
set(HANIM_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. CACHE PATH "The hanim-stream checkout")
get_filename_component(HANIM_ROOT ${HANIM_ROOT} ABSOLUTE)
set(HANIM_BUILD_RENDERER ON)
set(HANIM_WEB ON)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
# The libraries catch (std::bad_alloc, Duktape's errors as C++ exceptions): emscripten's default
# compiles catch blocks away (-fignore-exceptions), so exceptions are on, compile and link.
string(APPEND CMAKE_C_FLAGS " -fexceptions")
string(APPEND CMAKE_CXX_FLAGS " -fexceptions")
string(APPEND CMAKE_EXE_LINKER_FLAGS " -fexceptions")
# Release is -O2 (emscripten's CMake default is -O3); MinSizeRel -Oz. docs/PERFORMANCE.md has both
# ("first frame with the tests' flags": -Oz but for the codec was measured and not kept). A -Oz
# on the codec's or the link's command line makes decoding 2-30x slower (MinSizeRel does):
# emscripten 3.1.6 keeps a -Oz seen anywhere on a command line (a later -O2 does not undo it),
# and a -Oz link takes its size-optimised libc (libc-optz).
set(CMAKE_C_FLAGS_RELEASE "-O2 -DNDEBUG")
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")
set(CMAKE_C_FLAGS_MINSIZEREL "-Oz -DNDEBUG")
set(CMAKE_CXX_FLAGS_MINSIZEREL "-Oz -DNDEBUG")
include(GNUInstallDirs)

# What the libraries' own CMakeLists expect of the top level.
add_library(hanim_warnings INTERFACE)
target_compile_options(hanim_warnings INTERFACE -Wall -Wextra $<$<BOOL:${HANIM_WERROR}>:-Werror>)
include(cmake/host_packages.cmake)  # glm (header-only, the host's), zlib's stand-in

add_subdirectory(${HANIM_ROOT}/core core)
add_subdirectory(${HANIM_ROOT}/vrml vrml)
add_subdirectory(${HANIM_ROOT}/hanim hanim)
add_subdirectory(${HANIM_ROOT}/runtime runtime)
add_subdirectory(${HANIM_ROOT}/codec codec)
add_subdirectory(${HANIM_ROOT}/stream stream)
include(cmake/freetype.cmake)  # Freetype::Freetype from Debian's source, for Text
include(cmake/render.cmake)  # hanim::render for WebGL 2
add_subdirectory(${HANIM_ROOT}/viewer/core viewer_core)  # what hanim-view does alike, GL-free

# The module: a C API (player.cpp) for the element, one .js + .wasm pair.
add_executable(hanim-player src/player.cpp)
target_link_libraries(hanim-player PRIVATE hanim::viewer_core hanim::render hanim::runtime hanim::stream hanim::hanim
  hanim::vrml hanim_warnings)
target_compile_options(hanim-player PRIVATE -Werror)  # the player's own code, always
set_target_properties(hanim-player PROPERTIES SUFFIX ".js"
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
set(HANIM_WEB_EXPORTS _malloc _free)
# The exports are read from player.cpp: configure again when it changes.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/player.cpp)
file(STRINGS src/player.cpp player_api REGEX "^HANIM_API [^(]*hp_[a-z_]+\\(")
foreach(line ${player_api})
  string(REGEX MATCH "hp_[a-z_]+" fn "${line}")
  list(APPEND HANIM_WEB_EXPORTS _${fn})
endforeach()
string(REPLACE ";" "," exports "${HANIM_WEB_EXPORTS}")
target_link_options(hanim-player PRIVATE
  -sMODULARIZE=1 -sEXPORT_NAME=HanimPlayerModule -sALLOW_MEMORY_GROWTH=1
  -sMIN_WEBGL_VERSION=2 -sMAX_WEBGL_VERSION=2 -sENVIRONMENT=web
  -sEXPORTED_FUNCTIONS=${exports}
  -sEXPORTED_RUNTIME_METHODS=ccall,cwrap,UTF8ToString,stringToUTF8,lengthBytesUTF8,HEAPU8
  -sTOTAL_STACK=1048576
  --extern-pre-js ${CMAKE_CURRENT_SOURCE_DIR}/hanim-warm.js
  --extern-post-js ${CMAKE_CURRENT_SOURCE_DIR}/hanim-player.js)
# One script for a page to include: the warm-up (hanim-warm.js: the GL start and the module's
# fetch), the module's factory, then the element (hanim-player.js of this folder) that wraps it
# and finds hanim-player.wasm beside itself.
set_property(TARGET hanim-player APPEND PROPERTY LINK_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/hanim-warm.js ${CMAKE_CURRENT_SOURCE_DIR}/hanim-player.js)

# The decode benchmark of tests/bench for wasm under node (scripts/bench_web.sh builds and runs it
# beside the native one; not part of the player, so not built by default).
add_executable(hanim-decode-pose-time EXCLUDE_FROM_ALL ${HANIM_ROOT}/tests/bench/decode_pose_time.cpp)
target_link_libraries(hanim-decode-pose-time PRIVATE hanim::codec hanim_warnings)
set_target_properties(hanim-decode-pose-time PROPERTIES SUFFIX ".js"
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
target_link_options(hanim-decode-pose-time PRIVATE -sENVIRONMENT=node -sNODERAWFS=1 -sWASM_ASYNC_COMPILATION=0
  -sALLOW_MEMORY_GROWTH=1)

# The page, and the sample world and motion the page shows, next to the module.
set(web_files ${CMAKE_CURRENT_SOURCE_DIR}/index.html ${CMAKE_CURRENT_SOURCE_DIR}/hanim-warm.js)
set(sample_files ${HANIM_ROOT}/samples/figure.wrl ${HANIM_ROOT}/samples/walk.bvh)
set(copied)
foreach(f ${web_files})
  get_filename_component(n ${f} NAME)
  add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/${n} COMMAND ${CMAKE_COMMAND} -E copy ${f}
    ${CMAKE_BINARY_DIR}/${n} DEPENDS ${f} VERBATIM)
  list(APPEND copied ${CMAKE_BINARY_DIR}/${n})
endforeach()
foreach(f ${sample_files})
  get_filename_component(n ${f} NAME)
  add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/worlds/${n} COMMAND ${CMAKE_COMMAND} -E copy ${f}
    ${CMAKE_BINARY_DIR}/worlds/${n} DEPENDS ${f} VERBATIM)
  list(APPEND copied ${CMAKE_BINARY_DIR}/worlds/${n})
endforeach()
# Text's fonts (fonts-dejavu-core's files, the ones fontconfig picks on the desktop), beside the
# script: the page fetches those a world's Text needs (hanim-player.js, fontsFor).
if(HANIM_RENDER_TEXT)
  foreach(n DejaVuSerif DejaVuSerif-Bold DejaVuSans DejaVuSans-Bold DejaVuSansMono
            DejaVuSansMono-Bold)
    set(f /usr/share/fonts/truetype/dejavu/${n}.ttf)
    if(NOT EXISTS ${f})
      message(FATAL_ERROR "${f} not found: install fonts-dejavu-core (scripts/deps.sh does)")
    endif()
    add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/${n}.ttf COMMAND ${CMAKE_COMMAND} -E copy ${f}
      ${CMAKE_BINARY_DIR}/${n}.ttf DEPENDS ${f} VERBATIM)
    list(APPEND copied ${CMAKE_BINARY_DIR}/${n}.ttf)
  endforeach()
endif()
add_custom_target(hanim-web-files ALL DEPENDS ${copied})
message(STATUS "hanim web player: render from ${HANIM_WEB_RENDER_FROM}, output in ${CMAKE_BINARY_DIR}")
