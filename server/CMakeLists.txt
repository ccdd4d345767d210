# server: the hdrcast commands as a library, and the thin hdrcast executable.
# The web page is built in: web/ becomes a generated source file.
file(GLOB HDRCAST_WEB_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/web/*)
string(REPLACE ";" "|" HDRCAST_WEB_FILE_LIST "${HDRCAST_WEB_FILES}")  # one argument
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp
  COMMAND ${CMAKE_COMMAND} "-DFILES=${HDRCAST_WEB_FILE_LIST}" -DOUT=${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  DEPENDS ${HDRCAST_WEB_FILES} ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  COMMENT "Embedding web/"
  VERBATIM)
add_library(hdrcast_server STATIC
  bench_decode.cpp
  bench_frames.cpp
  bench_key.cpp
  bench_peers.cpp
  bench_pipeline.cpp
  bench_report.cpp
  bench_shade.cpp
  bench_tonemap.cpp
  command_bench.cpp
  command_decode.cpp
  command_generate.cpp
  command_info.cpp
  command_render.cpp
  command_serve.cpp
  command_soak.cpp
  connection_socket.cpp
  frame_hub.cpp
  http_service.cpp
  jpeg_encoder.cpp
  lifo_thread_pool.cpp
  params_json.cpp
  pipeline.cpp
  playback_options.cpp
  process_stats.cpp
  row_team.cpp
  stage_stats.cpp
  stream_parts.cpp
  stream_sender.cpp
  trace_log.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp
)
target_include_directories(hdrcast_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hdrcast_server
  PUBLIC hdrcast_core hdrcast_image_io CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt spdlog::spdlog Threads::Threads
  PRIVATE hdrcast_warnings PkgConfig::TURBOJPEG PkgConfig::HTTPLIB)
target_include_directories(hdrcast_server SYSTEM PRIVATE /usr/include/stb)
target_compile_definitions(hdrcast_server PRIVATE HDRCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(hdrcast main.cpp)
target_link_libraries(hdrcast PRIVATE hdrcast_server hdrcast_warnings)
