# Parse-throughput benchmarks of hanim::vrml (built when HANIM_BUILD_BENCHMARKS is ON).
#   hanim_parse_bench  Google Benchmark: MB/s per input file (HANIM_BENCH_FILES, see the source).
#   hanim_parse_rss    parses one file once in a fresh process and prints wall time and peak RSS
#                      as one JSON line (a benchmark loop keeps its high-water mark, so memory is
#                      measured here instead).
# scripts/bench_parse.sh runs both side by side with the Coin3D peer; see docs/PERFORMANCE.md.
find_package(benchmark REQUIRED)

add_executable(hanim_parse_bench parse_bench.cpp)
target_link_libraries(hanim_parse_bench PRIVATE hanim::vrml benchmark::benchmark hanim_warnings)
# The checkout's top, for the default inputs (../shared/corpus, build/bench-data/big.wrl).
cmake_path(ABSOLUTE_PATH CMAKE_CURRENT_SOURCE_DIR OUTPUT_VARIABLE hanim_bench_top)
cmake_path(GET hanim_bench_top PARENT_PATH hanim_bench_top)
cmake_path(GET hanim_bench_top PARENT_PATH hanim_bench_top)
target_compile_definitions(hanim_parse_bench PRIVATE HANIM_BENCH_SOURCE_DIR="${hanim_bench_top}")

add_executable(hanim_parse_rss parse_rss.cpp)
target_link_libraries(hanim_parse_rss PRIVATE hanim::vrml hanim_warnings)

# hanim_runtime_bench: the VRML97 runtime's event cascade, 10,000 ROUTEs per frame.
add_executable(hanim_runtime_bench runtime_bench.cpp)
target_link_libraries(hanim_runtime_bench PRIVATE hanim::runtime benchmark::benchmark hanim_warnings)

# hanim_bvh_bench: read_bvh throughput in MB/s on the corpus's two largest BVH files, from memory.
add_executable(hanim_bvh_bench bvh_bench.cpp)
target_link_libraries(hanim_bvh_bench PRIVATE hanim::hanim benchmark::benchmark hanim_warnings)
target_compile_definitions(hanim_bvh_bench PRIVATE HANIM_BENCH_SOURCE_DIR="${hanim_bench_top}")

# hanim_fk_bench: forward kinematics per pose for a 22-joint and a 77-joint humanoid (corpus).
add_executable(hanim_fk_bench fk_bench.cpp)
target_link_libraries(hanim_fk_bench PRIVATE hanim::hanim benchmark::benchmark hanim_warnings)
target_compile_definitions(hanim_fk_bench PRIVATE HANIM_BENCH_SOURCE_DIR="${hanim_bench_top}")

# hanim_codec_bench: hanim::codec decode time per pose amortised over a paper30 block, and
# encode speed, on a synthetic 22-joint humanoid (tests/codec/synthetic.hpp).
add_executable(hanim_codec_bench codec_bench.cpp)
target_link_libraries(hanim_codec_bench PRIVATE hanim::codec benchmark::benchmark
  benchmark::benchmark_main hanim_warnings)

# hanim_keyed_bits: where the bits of version 4 keyed streams go, and what other residual
# coders and predictors would make of the same keys (a size model, issue 17 items 3 and 4).
add_executable(hanim_keyed_bits keyed_bits.cpp)
target_link_libraries(hanim_keyed_bits PRIVATE hanim::codec hanim_warnings)
target_include_directories(hanim_keyed_bits PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../codec)

# hanim_encode_bench: the keyed encoder's search on a long corpus clip with 1 and 2 threads
# (seconds of motion per wall-clock second; issue 17 item 6).
add_executable(hanim_encode_bench encode_bench.cpp)
target_link_libraries(hanim_encode_bench PRIVATE hanim::stream benchmark::benchmark
  hanim_warnings)
target_compile_definitions(hanim_encode_bench PRIVATE HANIM_BENCH_SOURCE_DIR="${hanim_bench_top}")

# hanim_live_latency: a frame entering a live stream to its pose leaving the client's decoder,
# per live representation, over loopback HTTP (a real-time measurement, not a Google Benchmark).
add_executable(hanim_live_latency live_latency.cpp)
target_link_libraries(hanim_live_latency PRIVATE hanim::net hanim_warnings)

# hanim_capacity: how many concurrent clients of one live representation `hanim serve` keeps on
# time (one epoll loop reads and decodes them all, so the measuring side stays light).
add_executable(hanim_capacity capacity.cpp)
target_link_libraries(hanim_capacity PRIVATE hanim::codec hanim::stream hanim_test_process hanim_warnings)

# hanim_view_stream_bench: hanim-view's work per frame drawn while a live stream plays (a block
# received, the clip brought up to date, the frame's pose), at minute 1 and minute 30 of the
# stream (viewer/view/stream_clip.hpp; needs the renderer build, which builds hanim-view).
if(TARGET hanim_view_stream)
  add_executable(hanim_view_stream_bench view_stream_bench.cpp)
  target_include_directories(hanim_view_stream_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../support)
  target_link_libraries(hanim_view_stream_bench PRIVATE hanim_view_stream hanim::vrml
    benchmark::benchmark hanim_warnings)
  target_compile_definitions(hanim_view_stream_bench PRIVATE
    HANIM_BENCH_SOURCE_DIR="${hanim_bench_top}")
endif()

# hanim_geometry_bench: first frame of a 1000 x 1000 ElevationGrid and of an Extrusion with a
# 10,000-point spine (mesh build, world build, upload and one OSMesa frame; issue 14).
if(TARGET hanim_render_osmesa)
  add_executable(hanim_geometry_bench geometry_bench.cpp)
  target_link_libraries(hanim_geometry_bench PRIVATE hanim::render hanim::render_osmesa
    benchmark::benchmark hanim_warnings)
  target_include_directories(hanim_geometry_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../support)
  # hanim_environment_bench: one frame with and without the Background pass and Fog (issue 14).
  add_executable(hanim_environment_bench environment_bench.cpp)
  target_link_libraries(hanim_environment_bench PRIVATE hanim::render hanim::render_osmesa
    benchmark::benchmark hanim_warnings)
  target_include_directories(hanim_environment_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../support)
  target_compile_definitions(hanim_environment_bench PRIVATE
    HANIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # hanim_nancy_frame_bench: Nancy walking per frame, as a clip (before issue 15) and through the
  # VRML97 runtime (after), CPU only and with a 640x480 draw.
  add_executable(hanim_nancy_frame_bench nancy_frame_bench.cpp)
  target_link_libraries(hanim_nancy_frame_bench PRIVATE hanim::render hanim::render_osmesa
    hanim::runtime hanim::hanim benchmark::benchmark hanim_warnings)
  target_compile_definitions(hanim_nancy_frame_bench PRIVATE
    HANIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # hanim_world_update_bench: a morphing face set rebuilt and uploaded again per frame (issue 15).
  add_executable(hanim_world_update_bench world_update_bench.cpp)
  target_link_libraries(hanim_world_update_bench PRIVATE hanim::render hanim::render_osmesa
    hanim::runtime benchmark::benchmark hanim_warnings)
  target_include_directories(hanim_world_update_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../support)
endif()

# hanim_decode_pose_time: ns per decoded pose of real stream files, a plain timing loop so that the
# same source also builds for wasm (viewer/web's hanim-decode-pose-time); scripts/bench_web.sh runs
# the two side by side.
add_executable(hanim_decode_pose_time decode_pose_time.cpp)
target_link_libraries(hanim_decode_pose_time PRIVATE hanim::codec hanim_warnings)
