# server: the pipeline (threads from decode to JPEG), the channels that start and stop
# pipelines on demand, and the HTTP service in front of them.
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
set(root ${CMAKE_CURRENT_SOURCE_DIR})
hdrcast_part(pipeline ${root} DEPENDS base envmap exposure gain_map image_io resize rgbe scene stability
  tonemap SOURCES pipeline/decode_stage.cpp pipeline/encode_stage.cpp pipeline/folder_watch.cpp
  pipeline/frame_cache.cpp pipeline/frame_cache_budget.cpp pipeline/frame_hub.cpp pipeline/frame_list.cpp pipeline/in_order_publisher.cpp
  pipeline/jpeg_encoder.cpp pipeline/map_stage.cpp pipeline/pacing.cpp pipeline/pipeline.cpp
  pipeline/pipeline_state.cpp pipeline/stage_status.cpp pipeline/row_team.cpp pipeline/path_cache.cpp
  pipeline/path_choice.cpp pipeline/renditions.cpp pipeline/stage_stats.cpp
  pipeline/trace_log.cpp
  LIBS nlohmann_json::nlohmann_json fmt::fmt spdlog::spdlog Threads::Threads PkgConfig::TURBOJPEG)
hdrcast_part(channels ${root} DEPENDS base exposure pipeline scene SOURCES channels/channel.cpp
  channels/channel_manager.cpp channels/playlist.cpp channels/thumbnail.cpp
  LIBS spdlog::spdlog PkgConfig::TURBOJPEG)
hdrcast_part(http ${root} DEPENDS base channels exposure pipeline scene SOURCES
  http/basic_auth.cpp http/connection_gate.cpp http/connection_stream.cpp http/listen_socket.cpp
  http/http_service.cpp http/lifo_thread_pool.cpp http/params_json.cpp http/state_json.cpp
  http/stream_parts.cpp http/stream_query.cpp http/stream_sender.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp
  LIBS nlohmann_json::nlohmann_json spdlog::spdlog PkgConfig::HTTPLIB)
# The three parts, for what uses the server as a whole (the commands, the tests).
add_library(hdrcast_server INTERFACE)
target_link_libraries(hdrcast_server INTERFACE hdrcast_pipeline hdrcast_channels hdrcast_http
  hdrcast_core)
hdrcast_check_parts()
