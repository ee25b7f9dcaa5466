# Packages the libraries find_package() that emscripten's sysroot lacks.
#
# GLM is header-only: the host's (Debian libglm-dev) headers are used as they are, through a
# directory holding only a link to them (never the whole of /usr/include, whose libc headers
# would shadow emscripten's).
set(host_include ${CMAKE_BINARY_DIR}/host-include)
file(MAKE_DIRECTORY ${host_include})
if(NOT EXISTS /usr/include/glm/glm.hpp)
  message(FATAL_ERROR "GLM headers not found: install libglm-dev (scripts/deps.sh does)")
endif()
file(CREATE_LINK /usr/include/glm ${host_include}/glm SYMBOLIC)
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/glm-config)
file(WRITE ${CMAKE_BINARY_DIR}/glm-config/glmConfig.cmake "
if(NOT TARGET glm::glm)
  add_library(glm::glm INTERFACE IMPORTED GLOBAL)
  set_target_properties(glm::glm PROPERTIES INTERFACE_INCLUDE_DIRECTORIES ${host_include})
endif()
")
set(glm_DIR ${CMAKE_BINARY_DIR}/glm-config CACHE PATH "GLM's config (the host's headers)" FORCE)

# nlohmann-json (the stream library's manifest), header-only: the same directory of links and a
# config of its own, as for GLM.
if(NOT EXISTS /usr/include/nlohmann/json.hpp)
  message(FATAL_ERROR "nlohmann/json.hpp not found: install nlohmann-json3-dev (scripts/deps.sh does)")
endif()
file(CREATE_LINK /usr/include/nlohmann ${host_include}/nlohmann SYMBOLIC)
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/nlohmann-config)
file(WRITE ${CMAKE_BINARY_DIR}/nlohmann-config/nlohmann_jsonConfig.cmake "
if(NOT TARGET nlohmann_json::nlohmann_json)
  add_library(nlohmann_json::nlohmann_json INTERFACE IMPORTED GLOBAL)
  set_target_properties(nlohmann_json::nlohmann_json PROPERTIES INTERFACE_INCLUDE_DIRECTORIES ${host_include})
endif()
")
file(WRITE ${CMAKE_BINARY_DIR}/nlohmann-config/nlohmann_jsonConfigVersion.cmake "
set(PACKAGE_VERSION 3.11.2)
if(PACKAGE_FIND_VERSION VERSION_GREATER PACKAGE_VERSION)
  set(PACKAGE_VERSION_COMPATIBLE FALSE)
else()
  set(PACKAGE_VERSION_COMPATIBLE TRUE)
endif()
")
set(nlohmann_json_DIR ${CMAKE_BINARY_DIR}/nlohmann-config CACHE PATH "nlohmann-json's config (the host's headers)" FORCE)

# fast_float and fmt (core's floating-point from_chars/to_chars), header-only: the same directory
# of links (core's cache paths), since emscripten's sysroot has neither.
foreach(lib fast_float fmt)
  if(NOT EXISTS /usr/include/${lib})
    message(FATAL_ERROR "/usr/include/${lib} not found: install libfast-float-dev and libfmt-dev "
      "(scripts/deps.sh does)")
  endif()
  file(CREATE_LINK /usr/include/${lib} ${host_include}/${lib} SYMBOLIC)
endforeach()
set(HANIM_FAST_FLOAT_INCLUDE_DIR ${host_include} CACHE PATH "fast_float's headers" FORCE)
set(HANIM_FMT_INCLUDE_DIR ${host_include} CACHE PATH "fmt's headers" FORCE)

# Duktape (the runtime's Script engine) is compiled from the host's source, as on the desktop.
set(HANIM_DUKTAPE_SOURCE /usr/share/duktape/duktape.c CACHE FILEPATH "Duktape source")

# zlib: no port (they download). gzip worlds are inflated by the page (DecompressionStream) before
# their bytes reach the module, so vrml's inflate is never reached with gzip bytes; it links
# against this stand-in, whose inflateInit2 fails ("zlib did not start"), so a gzip stream that
# did get through is a diagnostic, not a crash.
add_library(hanim_web_zlib STATIC ${CMAKE_CURRENT_LIST_DIR}/../src/shim/zlib_stub.cpp)
target_include_directories(hanim_web_zlib PUBLIC ${CMAKE_CURRENT_LIST_DIR}/../src/shim/zlib)
add_library(ZLIB::ZLIB ALIAS hanim_web_zlib)
