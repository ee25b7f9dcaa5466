# hanim::core — what the libraries' diagnostics share: Severity, the code-table lookup and the
# file:line:col formatter; the bounded read of a local file; floating-point from_chars/to_chars.
# vrml and codec both depend on it and not on each other.
add_library(hanim_core src/charconv.cpp src/diagnostics.cpp src/file.cpp)
add_library(hanim::core ALIAS hanim_core)
set_target_properties(hanim_core PROPERTIES EXPORT_NAME core OUTPUT_NAME hanim_core)
target_include_directories(hanim_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(hanim_core PRIVATE $<BUILD_INTERFACE:hanim_warnings>)
# fast_float (Debian libfast-float-dev) reads and fmt (libfmt-dev) writes floating-point numbers
# in charconv.cpp only, both header-only (no libfmt to link, on the web build either): emscripten
# 3.1.6's libc++ has no floating-point std::from_chars/to_chars. The cache paths let the web build
# point at a directory holding just these headers.
find_path(HANIM_FAST_FLOAT_INCLUDE_DIR fast_float/fast_float.h REQUIRED)
find_path(HANIM_FMT_INCLUDE_DIR fmt/format.h REQUIRED)
target_include_directories(hanim_core SYSTEM PRIVATE
  $<BUILD_INTERFACE:${HANIM_FAST_FLOAT_INCLUDE_DIR}> $<BUILD_INTERFACE:${HANIM_FMT_INCLUDE_DIR}>)
set_source_files_properties(src/charconv.cpp PROPERTIES COMPILE_DEFINITIONS FMT_HEADER_ONLY)
install(TARGETS hanim_core EXPORT hanimTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/hanim DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
