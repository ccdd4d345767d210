# libFuzzer targets (clang, -DHDRCAST_FUZZ=ON): scripts/fuzz builds and runs them in build-fuzz.
foreach(target rgbe scene params head exr piz)
  add_executable(hdrcast_fuzz_${target} ${target}_fuzz.cpp)
  target_link_libraries(hdrcast_fuzz_${target} PRIVATE hdrcast_core hdrcast_options)
  target_link_options(hdrcast_fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
# The params and stream-query parsers alone, without the HTTP code around them.
target_sources(hdrcast_fuzz_params PRIVATE ${PROJECT_SOURCE_DIR}/server/http/params_json.cpp
  ${PROJECT_SOURCE_DIR}/server/http/stream_query.cpp)
target_include_directories(hdrcast_fuzz_params PRIVATE ${PROJECT_SOURCE_DIR}/server)
target_link_libraries(hdrcast_fuzz_params PRIVATE nlohmann_json::nlohmann_json fmt::fmt)
# The gate's look at a request head, and cpp-httplib's reading and routing of what it passes.
target_sources(hdrcast_fuzz_head PRIVATE ${PROJECT_SOURCE_DIR}/server/http/connection_gate.cpp)
target_include_directories(hdrcast_fuzz_head PRIVATE ${PROJECT_SOURCE_DIR}/server)
target_link_libraries(hdrcast_fuzz_head PRIVATE fmt::fmt spdlog::spdlog PkgConfig::HTTPLIB)
# The float frames' reader: the OpenImageIO module it loads reads the fuzzed file.
target_link_libraries(hdrcast_fuzz_exr PRIVATE hdrcast_image_io)
# Our PIZ chunk decoder alone (compiled into hdrcast_image_io for the tests and this target).
target_link_libraries(hdrcast_fuzz_piz PRIVATE hdrcast_image_io)
