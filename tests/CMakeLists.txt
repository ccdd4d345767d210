# The GoogleTest suites, one executable per source tree (core, image_io, server, cli); the
# kernel families' suites run once per kernel the CPU supports.
include(GoogleTest)

# Under the sanitizers the test code itself (not the libraries it tests, which keep their
# optimisation) compiles at -O1: the sanitizer build of the tests took twice as long at -O2.
if(HDRCAST_SANITIZE)
  add_compile_options(-O1)
endif()

add_library(hdrcast_test_support STATIC support/test_support.cpp)
target_include_directories(hdrcast_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hdrcast_test_support PUBLIC hdrcast_core GTest::gtest hdrcast_warnings
  PRIVATE PkgConfig::TURBOJPEG)
target_compile_definitions(hdrcast_test_support PUBLIC
  HDRCAST_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  HDRCAST_EXE="$<TARGET_FILE:hdrcast>")
# `hdrcast serve` as a child process, for the suites that test the service end to end.
add_library(hdrcast_serve_support STATIC support/serve_process.cpp)
target_link_libraries(hdrcast_serve_support PUBLIC hdrcast_test_support nlohmann_json::nlohmann_json
  PkgConfig::HTTPLIB PRIVATE hdrcast_warnings PkgConfig::TURBOJPEG spdlog::spdlog)
add_dependencies(hdrcast_serve_support hdrcast)

# tests/core: no OpenImageIO, so each test process starts in milliseconds.
add_executable(hdrcast_core_tests
  core/base/kernel_dispatch_test.cpp
  core/base/row_runner_test.cpp
  core/envmap/cube_map_test.cpp
  core/envmap/shader_test.cpp
  core/exposure/adaptation_test.cpp
  core/exposure/live_params_test.cpp
  core/exposure/whole_range_test.cpp
  core/generate/sequence_generator_test.cpp
  core/key/key_meter_test.cpp
  core/key/kernels_test.cpp
  core/rgbe/header_test.cpp
  core/rgbe/kernels_test.cpp
  core/rgbe/orientation_test.cpp
  core/rgbe/regression_test.cpp
  core/rgbe/rle_loop_choice_test.cpp
  core/rgbe/roundtrip_test.cpp
  core/scene/scene_library_test.cpp
  core/scene/frame_format_test.cpp
  core/scene/frame_sequence_test.cpp
  core/scene/sample_sequences_test.cpp
  core/scene/scene_test.cpp
  core/scene/soak_bounds_test.cpp
  core/scene/stage_plan_test.cpp
  core/gain_map/gain_map_test.cpp
  core/gain_map/ultrahdr_file_test.cpp
  core/resize/area_resize_test.cpp
  core/stability/brightness_change_test.cpp
  core/stability/frequency_response_test.cpp
  core/stability/stability_meter_test.cpp
  core/stability/temporal_incoherence_test.cpp
  core/tonemap/effects_test.cpp
  core/tonemap/tone_mapper_test.cpp
)
target_link_libraries(hdrcast_core_tests PRIVATE hdrcast_test_support PkgConfig::TURBOJPEG GTest::gtest_main
  nlohmann_json::nlohmann_json hdrcast_warnings)
target_precompile_headers(hdrcast_core_tests PRIVATE <gtest/gtest.h> <vector> <string>)

# Our reader against OpenImageIO's, through the adapter (core/image_io).
add_executable(hdrcast_image_io_tests core/rgbe/openimageio_test.cpp
  core/image_io/float_frame_test.cpp core/image_io/half_to_float_test.cpp
  core/image_io/zip_reconstruct_test.cpp core/image_io/piz_decode_test.cpp)
target_link_libraries(hdrcast_image_io_tests PRIVATE hdrcast_test_support hdrcast_image_io GTest::gtest_main
  PkgConfig::OIIO PkgConfig::OPENEXR hdrcast_warnings)

# tests/server: the pipeline's threads and order, the HTTP pieces, and the service end to end.
add_executable(hdrcast_server_tests
  server/channels/channel_manager_test.cpp
  server/channels/channel_fault_test.cpp
  server/channels/channels_serve_test.cpp
  server/http/hostile_test.cpp
  server/http/connection_limits_test.cpp
  server/http/connection_gate_test.cpp
  server/http/lifo_thread_pool_test.cpp
  server/http/bandwidth_test.cpp
  server/http/hdr_stream_test.cpp
  server/http/clients_test.cpp
  server/http/stream_http_test.cpp
  server/http/serve_test.cpp
  server/http/state_json_test.cpp
  server/http/stream_parts_test.cpp
  server/http/stream_sender_test.cpp
  server/pipeline/pipeline_order_test.cpp
  server/pipeline/unreadable_frames_test.cpp
  server/pipeline/stability_input_test.cpp
  server/pipeline/frame_cache_test.cpp
  server/pipeline/row_team_test.cpp
  server/pipeline/path_cache_test.cpp
  server/pipeline/path_choice_test.cpp
  server/pipeline/jpeg_encoder_test.cpp
  server/pipeline/thread_priority_test.cpp
)
target_link_libraries(hdrcast_server_tests PRIVATE hdrcast_serve_support hdrcast_server GTest::gtest_main
  hdrcast_warnings PkgConfig::HTTPLIB PkgConfig::TURBOJPEG Threads::Threads)
# The served suites include cpp-httplib, nlohmann-json and GoogleTest in nearly every file: one
# precompiled header of them halves the suite's build (it is built three times by scripts/test).
target_precompile_headers(hdrcast_server_tests PRIVATE <gtest/gtest.h> <httplib.h>
  <nlohmann/json.hpp>)

# tests/cli: the commands as a user runs them.
add_executable(hdrcast_cli_tests
  cli/cli_test.cpp
  cli/playback_test.cpp
  cli/soak_stats_test.cpp
  cli/live_params_entry_test.cpp
  cli/float_frames_cli_test.cpp
  cli/soak_gate_test.cpp
)
target_link_libraries(hdrcast_cli_tests PRIVATE hdrcast_serve_support hdrcast_cli GTest::gtest_main
  hdrcast_warnings PkgConfig::EXPAT)
target_compile_definitions(hdrcast_cli_tests PRIVATE HDRCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_precompile_headers(hdrcast_cli_tests PRIVATE <gtest/gtest.h> <httplib.h>
  <nlohmann/json.hpp>)

# The suites that run the pipeline keep its measured paths (server/pipeline/path_cache.h) in
# the build tree, so a test run neither reads nor fills the user's cache.
set(HDRCAST_TEST_CACHE "HDRCAST_CACHE_DIR=${CMAKE_BINARY_DIR}/test-path-cache")
gtest_discover_tests(hdrcast_server_tests PROPERTIES ENVIRONMENT "${HDRCAST_TEST_CACHE}"
  DISCOVERY_TIMEOUT 60)
gtest_discover_tests(hdrcast_cli_tests PROPERTIES ENVIRONMENT "${HDRCAST_TEST_CACHE}"
  DISCOVERY_TIMEOUT 60)
gtest_discover_tests(hdrcast_image_io_tests DISCOVERY_TIMEOUT 60)
gtest_discover_tests(hdrcast_image_io_tests TEST_SUFFIX ".scalar"
  PROPERTIES ENVIRONMENT "HDRCAST_KERNEL=scalar" LABELS "kernel-scalar" DISCOVERY_TIMEOUT 60)

# Every test once with the best kernel (AVX-512 where the CPU has it); then, by a rule and not a
# list, every suite of a kernel family's folder (tests/core/{rgbe,key,tonemap,envmap}) again with
# each older kernel forced, so the decoder, key, tone map and shader run on the scalar path too
# (a kernel the CPU lacks is skipped, not failed). A suite renamed or added there keeps its runs.
gtest_discover_tests(hdrcast_core_tests DISCOVERY_TIMEOUT 60)
set(HDRCAST_PER_ISA_FILTER "")
foreach(family rgbe key tonemap envmap)
  file(GLOB family_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/${family}/*_test.cpp)
  foreach(test_file IN LISTS family_tests)
    file(STRINGS ${test_file} test_lines REGEX "^TEST(_P|_F)?\\([A-Za-z0-9_]+,")
    foreach(line IN LISTS test_lines)
      string(REGEX REPLACE "^TEST(_P|_F)?\\(([A-Za-z0-9_]+),.*" "\\2" suite "${line}")
      # A plain suite, and a parameterised one under any instantiation prefix.
      list(APPEND HDRCAST_PER_ISA_FILTER "${suite}.*" "*/${suite}.*")
    endforeach()
  endforeach()
endforeach()
list(REMOVE_DUPLICATES HDRCAST_PER_ISA_FILTER)
list(JOIN HDRCAST_PER_ISA_FILTER ":" HDRCAST_PER_ISA_FILTER)
foreach(isa scalar sse2 avx2)
  gtest_discover_tests(hdrcast_core_tests
    TEST_FILTER "${HDRCAST_PER_ISA_FILTER}"
    TEST_SUFFIX ".${isa}"
    PROPERTIES ENVIRONMENT "HDRCAST_KERNEL=${isa}" LABELS "kernel-${isa}"
    DISCOVERY_TIMEOUT 60)
endforeach()

# The page in headless Chromium (tests/browser, playwright-core): scripts/test installs Debian's
# chromium and the npm package, then turns this on.
option(HDRCAST_BROWSER_TESTS "Run the headless Chromium test of the page" OFF)
if(HDRCAST_BROWSER_TESTS)
  find_program(HDRCAST_NODE node REQUIRED)
  add_test(NAME Browser.StreamArrivesAndAControlChangesIt
    COMMAND ${HDRCAST_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/browser/stream_test.mjs $<TARGET_FILE:hdrcast>
            ${PROJECT_SOURCE_DIR}/sample_sequences/sky-day.json ${CMAKE_BINARY_DIR}/browser-screenshot.png)
  set_tests_properties(Browser.StreamArrivesAndAControlChangesIt PROPERTIES TIMEOUT 120 LABELS browser
    ENVIRONMENT "${HDRCAST_TEST_CACHE}")
  add_test(NAME Browser.LibraryCardsOpenTheirChannel
    COMMAND ${HDRCAST_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/browser/library_test.mjs $<TARGET_FILE:hdrcast>
            ${PROJECT_SOURCE_DIR}/sample_sequences ${CMAKE_BINARY_DIR}/browser-library.png)
  set_tests_properties(Browser.LibraryCardsOpenTheirChannel PROPERTIES TIMEOUT 120 LABELS browser
    ENVIRONMENT "${HDRCAST_TEST_CACHE}")
  add_test(NAME Browser.ControlAuthSignInUnlocksTheControls
    COMMAND ${HDRCAST_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/browser/signin_test.mjs $<TARGET_FILE:hdrcast>
            ${PROJECT_SOURCE_DIR}/sample_sequences/sky-day.json)
  set_tests_properties(Browser.ControlAuthSignInUnlocksTheControls PROPERTIES TIMEOUT 120 LABELS browser
    ENVIRONMENT "${HDRCAST_TEST_CACHE}")
  add_test(NAME Browser.AKioskComesBackAfterEveryRestart
    COMMAND ${HDRCAST_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/browser/kiosk_test.mjs $<TARGET_FILE:hdrcast>
            ${PROJECT_SOURCE_DIR}/sample_sequences/sky-day.json ${PROJECT_SOURCE_DIR}/sample_sequences)
  set_tests_properties(Browser.AKioskComesBackAfterEveryRestart PROPERTIES TIMEOUT 240 LABELS browser
    ENVIRONMENT "${HDRCAST_TEST_CACHE}")
  add_test(NAME Browser.ThePageFitsAPhoneAndALaptop
    COMMAND ${HDRCAST_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/browser/layout_test.mjs $<TARGET_FILE:hdrcast>
            ${PROJECT_SOURCE_DIR}/sample_sequences/sky-day.json ${CMAKE_BINARY_DIR}/browser-phone.png
            ${CMAKE_BINARY_DIR}/browser-laptop.png)
  set_tests_properties(Browser.ThePageFitsAPhoneAndALaptop PROPERTIES TIMEOUT 120 LABELS browser
    ENVIRONMENT "${HDRCAST_TEST_CACHE}")
  add_test(NAME Browser.HdrStreamDecodesAndFollowsTheScreen
    COMMAND ${HDRCAST_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/browser/hdr_test.mjs $<TARGET_FILE:hdrcast>
            ${PROJECT_SOURCE_DIR}/sample_sequences/sky-day.json)
  set_tests_properties(Browser.HdrStreamDecodesAndFollowsTheScreen PROPERTIES TIMEOUT 120 LABELS browser
    ENVIRONMENT "${HDRCAST_TEST_CACHE}")
endif()
