# hanim::runtime — the VRML97 runtime beside vrml: field values, ROUTEs and the event cascade,
# TimeSensors on a caller-driven clock, the interpolators, Scripts (Duktape). Depends on vrml, on
# hanim (the motion stream as events into Joints: joint_events.hpp) and GLM: no GL, no window, no
# clock.
find_package(glm REQUIRED)

# Duktape from Debian's duktape-dev, built here from its source (/usr/share/duktape) rather than
# linked as libduktape.so: the packaged library is built without the execution-timeout hook the
# Script sandbox needs, and with setjmp/longjmp, which would skip the destructors of the C++ frames
# between a script and the error. Our duk_config.h is Debian's with three defines put in at its
# override point; the source is compiled as C++ (Duktape supports it) so errors are C++ exceptions.
find_file(HANIM_DUKTAPE_SOURCE duktape.c PATHS /usr/share/duktape NO_DEFAULT_PATH)
if(NOT HANIM_DUKTAPE_SOURCE)
  message(FATAL_ERROR "Duktape source not found: install duktape-dev (scripts/deps.sh does)")
endif()
get_filename_component(duktape_dir ${HANIM_DUKTAPE_SOURCE} DIRECTORY)
set(duktape_out ${CMAKE_CURRENT_BINARY_DIR}/duktape)
file(READ ${duktape_dir}/duk_config.h duk_config)
string(FIND "${duk_config}" "/* __OVERRIDE_DEFINES__ */" override_at)
if(override_at LESS 0)
  message(FATAL_ERROR "${duktape_dir}/duk_config.h has no override point")
endif()
string(REPLACE "/* __OVERRIDE_DEFINES__ */" [=[/* hanim-stream: the Script sandbox */
#define DUK_USE_CPP_EXCEPTIONS
#define DUK_USE_INTERRUPT_COUNTER
#define DUK_USE_EXEC_TIMEOUT_CHECK(udata) hanim_duktape_timed_out(udata)
extern "C++" int hanim_duktape_timed_out(void* udata);]=] duk_config "${duk_config}")
file(WRITE ${duktape_out}/duk_config.h.new "${duk_config}")
file(COPY_FILE ${duktape_out}/duk_config.h.new ${duktape_out}/duk_config.h ONLY_IF_DIFFERENT)
file(COPY_FILE ${duktape_dir}/duktape.h ${duktape_out}/duktape.h ONLY_IF_DIFFERENT)
file(COPY_FILE ${duktape_dir}/duktape.c ${duktape_out}/duktape.cpp ONLY_IF_DIFFERENT)
set_source_files_properties(${duktape_out}/duktape.cpp PROPERTIES COMPILE_OPTIONS "-w;-O2")

# The ECMAScript prelude (the VRML field types of Annex C) as a string in the library.
set(prelude_cpp ${CMAKE_CURRENT_BINARY_DIR}/script_prelude.cpp)
add_custom_command(OUTPUT ${prelude_cpp}
  COMMAND ${CMAKE_COMMAND} -DINPUT=${CMAKE_CURRENT_SOURCE_DIR}/src/prelude.js
          -DOUTPUT=${prelude_cpp} -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_prelude.cmake
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/prelude.js ${CMAKE_CURRENT_SOURCE_DIR}/embed_prelude.cmake
  COMMENT "Embedding the Script prelude" VERBATIM)

add_library(hanim_runtime src/runtime.cpp src/interpolate.cpp src/sensors.cpp src/script_duktape.cpp
  src/joint_events.cpp
  ${prelude_cpp} ${duktape_out}/duktape.cpp)
add_library(hanim::runtime ALIAS hanim_runtime)
if(EMSCRIPTEN)
  # The page-JS engine (make_page_engine): its C++ half, and its JavaScript half put into every
  # module that links the runtime (--pre-js: inside the module's closure).
  target_sources(hanim_runtime PRIVATE src/script_page.cpp)
  find_package(nlohmann_json 3.10 REQUIRED)
  target_link_libraries(hanim_runtime PRIVATE nlohmann_json::nlohmann_json)
  target_link_options(hanim_runtime INTERFACE
    "SHELL:--pre-js ${CMAKE_CURRENT_SOURCE_DIR}/src/script_page.js")
  set_property(TARGET hanim_runtime APPEND PROPERTY INTERFACE_LINK_DEPENDS
    ${CMAKE_CURRENT_SOURCE_DIR}/src/script_page.js)
endif()
set_target_properties(hanim_runtime PROPERTIES EXPORT_NAME runtime OUTPUT_NAME hanim_runtime)
target_include_directories(hanim_runtime PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(hanim_runtime PRIVATE $<BUILD_INTERFACE:${duktape_out}>)
target_compile_definitions(hanim_runtime PRIVATE HANIM_VERSION="${PROJECT_VERSION}")
target_link_libraries(hanim_runtime PUBLIC hanim::vrml hanim::hanim PRIVATE glm::glm
  $<BUILD_INTERFACE:hanim_warnings>)
install(TARGETS hanim_runtime EXPORT hanimTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/hanim DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
