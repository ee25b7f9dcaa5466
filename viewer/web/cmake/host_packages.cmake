# Packages the libraries find_package() that emscripten's sysroot lacks.
#
# Header-only host packages (Debian's) are used as they are, through a directory holding only
# links to them (never the whole of /usr/include, whose libc headers would shadow emscripten's).
set(host_include ${CMAKE_BINARY_DIR}/host-include)
file(MAKE_DIRECTORY ${host_include})

# A header-only host package as find_package(PACKAGE) finds it: a link to /usr/include/DIR in
# host_include, and a config that makes TARGET (an interface target on host_include) and says
# VERSION, written into the build directory.
function(hanim_host_header_package package target dir header version debian)
  if(NOT EXISTS /usr/include/${dir}/${header})
    message(FATAL_ERROR "${dir}/${header} not found: install ${debian} (scripts/deps.sh does)")
  endif()
  file(CREATE_LINK /usr/include/${dir} ${host_include}/${dir} SYMBOLIC)
  set(config ${CMAKE_BINARY_DIR}/${package}-config)
  file(MAKE_DIRECTORY ${config})
  file(WRITE ${config}/${package}Config.cmake "
if(NOT TARGET ${target})
  add_library(${target} INTERFACE IMPORTED GLOBAL)
  set_target_properties(${target} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES ${host_include})
endif()
")
  file(WRITE ${config}/${package}ConfigVersion.cmake "
set(PACKAGE_VERSION ${version})
if(PACKAGE_FIND_VERSION VERSION_GREATER PACKAGE_VERSION)
  set(PACKAGE_VERSION_COMPATIBLE FALSE)
else()
  set(PACKAGE_VERSION_COMPATIBLE TRUE)
endif()
")
  set(${package}_DIR ${config} CACHE PATH "${package}'s config (the host's headers)" FORCE)
endfunction()

# GLM (everything's math) and nlohmann-json (the stream library's manifest), at Debian 12's
# versions.
hanim_host_header_package(glm glm::glm glm glm.hpp 0.9.9.8 libglm-dev)
hanim_host_header_package(nlohmann_json nlohmann_json::nlohmann_json nlohmann json.hpp 3.11.2
  nlohmann-json3-dev)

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
