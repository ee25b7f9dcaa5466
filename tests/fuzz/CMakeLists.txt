# libFuzzer targets (HANIM_BUILD_FUZZERS=ON, clang only): every parser of outside input. The
# whole build must then be instrumented: scripts/fuzz.sh configures build-fuzz/ with clang,
# -fsanitize=address,undefined and -fsanitize=fuzzer-no-link for the libraries.
foreach(target vrml bvh stream manifest http)
  add_executable(hanim_${target}_fuzz ${target}_fuzz.cpp)
  target_link_options(hanim_${target}_fuzz PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(hanim_vrml_fuzz PRIVATE hanim::vrml)
target_link_libraries(hanim_bvh_fuzz PRIVATE hanim::hanim)
target_link_libraries(hanim_stream_fuzz PRIVATE hanim::codec)
target_link_libraries(hanim_manifest_fuzz PRIVATE hanim::net)
target_link_libraries(hanim_http_fuzz PRIVATE hanim::net)
target_compile_definitions(hanim_http_fuzz PRIVATE
  HANIM_FUZZ_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
