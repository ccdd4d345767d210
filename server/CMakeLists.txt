# server: the hdrcast commands as a library, and the thin hdrcast executable.
add_library(hdrcast_server STATIC
  bench_decode.cpp
  bench_frames.cpp
  bench_key.cpp
  bench_peers.cpp
  bench_report.cpp
  bench_shade.cpp
  bench_tonemap.cpp
  command_bench.cpp
  command_decode.cpp
  command_generate.cpp
  command_info.cpp
)
target_include_directories(hdrcast_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hdrcast_server
  PUBLIC hdrcast_core hdrcast_image_io CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt
  PRIVATE hdrcast_warnings PkgConfig::TURBOJPEG)
target_include_directories(hdrcast_server SYSTEM PRIVATE /usr/include/stb)

add_executable(hdrcast main.cpp)
target_link_libraries(hdrcast PRIVATE hdrcast_server hdrcast_warnings)
