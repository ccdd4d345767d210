# Finds the Debian-packaged libraries hdrcast builds on.
find_package(PkgConfig REQUIRED)
# OpenImageIO through pkg-config: its CMake config names /usr/include/opencv4, absent without OpenCV.
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
# OpenEXR's own API for .exr frames (image_io/exr_frame_reader.h): the version OpenImageIO uses.
pkg_check_modules(OPENEXR REQUIRED IMPORTED_TARGET OpenEXR)
# libdeflate inflates OpenEXR's ZIP chunks 1.6 times faster than zlib (image_io/exr_chunk_reader.h).
pkg_check_modules(DEFLATE REQUIRED IMPORTED_TARGET libdeflate)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(fmt CONFIG REQUIRED)
find_package(spdlog CONFIG REQUIRED)
find_package(Threads REQUIRED)
pkg_check_modules(TURBOJPEG REQUIRED IMPORTED_TARGET libturbojpeg)
# Debian builds cpp-httplib as a shared library (with its OpenSSL, zlib and Brotli options).
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
if(HDRCAST_BUILD_TESTS)
  find_package(GTest CONFIG REQUIRED)
  # Expat parses the JUnit XML `soak --junit` writes, in the tests that check it.
  pkg_check_modules(EXPAT REQUIRED IMPORTED_TARGET expat)
endif()
if(HDRCAST_BUILD_BENCH)
  find_package(benchmark CONFIG REQUIRED)
  pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
endif()
