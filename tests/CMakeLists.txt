# hdrcast_tests: GoogleTest suites; the decoder suites run once per kernel the CPU supports.
include(GoogleTest)

add_library(hdrcast_test_support STATIC test_support.cpp)
target_include_directories(hdrcast_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hdrcast_test_support PUBLIC hdrcast_core GTest::gtest hdrcast_warnings)
target_compile_definitions(hdrcast_test_support PUBLIC
  HDRCAST_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  HDRCAST_EXE="$<TARGET_FILE:hdrcast>")

# Core suites: no OpenImageIO, so each test process starts in milliseconds.
add_executable(hdrcast_tests
  adaptation_test.cpp
  cube_map_test.cpp
  effects_test.cpp
  envmap_test.cpp
  frame_sequence_test.cpp
  image_key_test.cpp
  live_params_test.cpp
  row_runner_test.cpp
  key_kernels_test.cpp
  rgbe_header_test.cpp
  rgbe_kernels_test.cpp
  rgbe_orientation_test.cpp
  rgbe_regression_test.cpp
  rgbe_roundtrip_test.cpp
  sample_sequences_test.cpp
  scene_test.cpp
  sequence_generator_test.cpp
  tonemap_test.cpp
)
target_link_libraries(hdrcast_tests PRIVATE hdrcast_test_support PkgConfig::TURBOJPEG GTest::gtest_main
  hdrcast_warnings)

# Suites that need OpenImageIO or the executable.
add_executable(hdrcast_io_tests
  cli_test.cpp
  hostile_test.cpp
  pipeline_order_test.cpp
  playback_test.cpp
  rgbe_openimageio_test.cpp
  row_team_test.cpp
  serve_process.cpp
  serve_test.cpp
  stream_parts_test.cpp
  stream_sender_test.cpp
)
target_link_libraries(hdrcast_io_tests PRIVATE hdrcast_test_support hdrcast_image_io hdrcast_server
  nlohmann_json::nlohmann_json GTest::gtest_main hdrcast_warnings PkgConfig::HTTPLIB PkgConfig::TURBOJPEG Threads::Threads)
add_dependencies(hdrcast_io_tests hdrcast)
gtest_discover_tests(hdrcast_io_tests DISCOVERY_TIMEOUT 60)
gtest_discover_tests(hdrcast_io_tests TEST_FILTER "RgbeOpenImageIO*" TEST_SUFFIX ".scalar"
  PROPERTIES ENVIRONMENT "HDRCAST_KERNEL=scalar" LABELS "kernel-scalar" DISCOVERY_TIMEOUT 60)

# Every test once with the best kernel (AVX-512 where the CPU has it); the decoder suites again
# with each older kernel forced, so the whole decoder runs on the scalar path too (a kernel
# the CPU lacks is skipped, not failed).
gtest_discover_tests(hdrcast_tests DISCOVERY_TIMEOUT 60)
set(HDRCAST_DECODER_SUITES "CubeMap*:ImageKey*:ToneMapper*:RgbeRoundTrip*:RgbeEncode*:RgbeDecode*:RgbeOrientation*:Isa/RgbeRegression*:RgbeRegressionValues*:RgbeLiteralMarkers*:RgbeTruncation*")
foreach(isa scalar sse2 avx2)
  gtest_discover_tests(hdrcast_tests
    TEST_FILTER "Files/RgbeRegression*:${HDRCAST_DECODER_SUITES}"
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
  set_tests_properties(Browser.StreamArrivesAndAControlChangesIt PROPERTIES TIMEOUT 120 LABELS browser)
endif()
