# hanim::viewer_core: what hanim-view (viewer/view) and the web player (viewer/web) do alike with
# a world, GL-free and print-free: the world flattened and its humanoid found, the motion put on
# the humanoid's skeleton and posted into its Joints, and the VRML97 runtime run with its changes
# carried into the World. Drawing (the Renderer), files, the network and the output are the
# programs'. Built by both CMake projects (the web one add_subdirectory()s it); not installed.
add_library(hanim_viewer_core STATIC src/world.cpp src/motion.cpp src/run.cpp)
add_library(hanim::viewer_core ALIAS hanim_viewer_core)
target_include_directories(hanim_viewer_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hanim_viewer_core PUBLIC hanim::render hanim::runtime hanim::stream
  hanim::hanim hanim::vrml PRIVATE hanim_warnings)
