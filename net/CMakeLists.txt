# hanim::net — motion over HTTP: the server (Boost.Beast + Boost.Asio), the libcurl client (a
# transport and a thread around hanim::stream's ClientCore) and the catalog of what is served.
# Encoding and decoding clips, the manifest and the client's logic are hanim::stream's.
file(GLOB net_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(hanim_net ${net_sources})
add_library(hanim::net ALIAS hanim_net)
set_target_properties(hanim_net PROPERTIES EXPORT_NAME net OUTPUT_NAME hanim_net)
target_include_directories(hanim_net PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(hanim_net PUBLIC hanim::stream hanim::hanim hanim::codec PRIVATE $<BUILD_INTERFACE:hanim_warnings>)
# The server is Boost.Beast's request parser on Boost.Asio (Debian's libboost-dev 1.74,
# header-only), the client libcurl; both stay private to hanim::net.
find_package(Boost 1.74 REQUIRED)
find_package(CURL REQUIRED)
find_package(Threads REQUIRED)
# The /streams listing is JSON through nlohmann-json (header-only, private).
find_package(nlohmann_json 3.10 REQUIRED)
# Installed consumers get plain library names (the config file need not find them again).
target_link_libraries(hanim_net PRIVATE $<BUILD_INTERFACE:Boost::headers>
  $<BUILD_INTERFACE:CURL::libcurl> $<BUILD_INTERFACE:Threads::Threads>
  $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>
  $<INSTALL_INTERFACE:curl> $<INSTALL_INTERFACE:pthread>)
install(TARGETS hanim_net EXPORT hanimTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/hanim DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
