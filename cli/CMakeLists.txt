# cli: the hdrcast commands as a library (the tests run them in process too), the `hdrcast bench`
# stages, and the thin hdrcast executable, written to the top of the build folder.
add_library(hdrcast_cli STATIC
  bench_stages/decode.cpp
  bench_stages/float_decode.cpp
  bench_stages/frames.cpp
  bench_stages/gain_map.cpp
  bench_stages/key.cpp
  bench_stages/machine.cpp
  bench_stages/peers.cpp
  bench_stages/pictures.cpp
  bench_stages/pipeline.cpp
  bench_stages/report.cpp
  bench_stages/shade.cpp
  bench_stages/stability.cpp
  bench_stages/thread_cpu.cpp
  bench_stages/tonemap.cpp
  command_bench.cpp
  compare_plot.cpp
  command_decode.cpp
  command_generate.cpp
  command_info.cpp
  command_render.cpp
  command_serve.cpp
  command_soak.cpp
  playback_options.cpp
  process_stats.cpp
  soak_compare.cpp
  soak_reports.cpp
  soak_stats.cpp
)
target_include_directories(hdrcast_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hdrcast_cli
  PUBLIC hdrcast_server hdrcast_image_io CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt spdlog::spdlog
  PRIVATE hdrcast_warnings)
target_include_directories(hdrcast_cli SYSTEM PRIVATE /usr/include/stb)
target_compile_definitions(hdrcast_cli PRIVATE HDRCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(hdrcast main.cpp)
target_link_libraries(hdrcast PRIVATE hdrcast_cli hdrcast_warnings)
set_target_properties(hdrcast PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
