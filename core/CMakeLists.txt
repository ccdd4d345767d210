# core: formats and numerics, no threads and no sockets.
add_library(hdrcast_core STATIC
  error.cpp
  file_bytes.cpp
  kernel_isa.cpp
  orientation.cpp
  procedural_sky.cpp
  rgbe_decoder.cpp
  rgbe_encode.cpp
  rgbe_header.cpp
  rgbe_kernels_avx2.cpp
  rgbe_kernels_scalar.cpp
  rgbe_kernels_sse2.cpp
  rgbe_writer.cpp
  xyz_to_rec709.cpp
)
target_include_directories(hdrcast_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hdrcast_core
  PUBLIC fmt::fmt
  PRIVATE hdrcast_warnings hdrcast_options)
target_link_libraries(hdrcast_core INTERFACE hdrcast_options)
# Each SIMD file is compiled for its own instruction set and only called when the CPU has it.
set_source_files_properties(rgbe_kernels_sse2.cpp PROPERTIES COMPILE_OPTIONS "-msse2")
set_source_files_properties(rgbe_kernels_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2")

# The OpenImageIO adapter on its own: OpenImageIO brings some 260 shared libraries, a third of
# a second of loading, which only what reads or writes other formats should pay.
add_library(hdrcast_image_io STATIC float_image_io.cpp)
target_link_libraries(hdrcast_image_io PUBLIC hdrcast_core PRIVATE PkgConfig::OIIO hdrcast_warnings)
