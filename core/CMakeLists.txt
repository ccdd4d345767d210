# core: formats and numerics, no threads and no sockets.
add_library(hdrcast_core STATIC
  adaptation.cpp
  cube_map.cpp
  effects.cpp
  envmap_renderer.cpp
  error.cpp
  exposure_controller.cpp
  file_bytes.cpp
  frame_sequence.cpp
  generate_cuts.cpp
  generate_extremes.cpp
  generate_night_city.cpp
  generate_orbit.cpp
  generate_sky_day.cpp
  generate_strobe.cpp
  generate_sweep.cpp
  generate_tunnel_exit.cpp
  image_key.cpp
  kernel_isa.cpp
  live_params.cpp
  key_kernels_avx2.cpp
  key_kernels_avx512.cpp
  key_kernels_scalar.cpp
  key_kernels_sse2.cpp
  orientation.cpp
  procedural_sky.cpp
  rgbe_decoder.cpp
  rgbe_encode.cpp
  rgbe_header.cpp
  rgbe_kernels_avx2.cpp
  rgbe_kernels_scalar.cpp
  rgbe_kernels_sse2.cpp
  rgbe_writer.cpp
  scene.cpp
  sequence_generator.cpp
  shade_kernels_avx2.cpp
  shade_kernels_avx512.cpp
  shade_kernels_scalar.cpp
  shade_kernels_sse2.cpp
  stage_plan.cpp
  tone_mapper.cpp
  tonemap_kernels_avx2.cpp
  tonemap_kernels_avx512.cpp
  tonemap_kernels_scalar.cpp
  tonemap_kernels_sse2.cpp
  xyz_to_rec709.cpp
)
target_include_directories(hdrcast_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hdrcast_core
  PUBLIC fmt::fmt
  PRIVATE hdrcast_warnings hdrcast_options nlohmann_json::nlohmann_json)
target_link_libraries(hdrcast_core INTERFACE hdrcast_options)
# Each SIMD file is compiled for its own instruction set and only called when the CPU has it.
set_source_files_properties(rgbe_kernels_sse2.cpp key_kernels_sse2.cpp tonemap_kernels_sse2.cpp shade_kernels_sse2.cpp PROPERTIES COMPILE_OPTIONS "-msse2")
set_source_files_properties(rgbe_kernels_avx2.cpp key_kernels_avx2.cpp tonemap_kernels_avx2.cpp shade_kernels_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2")
# GCC 12 warns inside its own avx512fintrin.h (the _mm512_undefined_* it passes to masked
# built-ins), so those files leave that warning out.
set_source_files_properties(key_kernels_avx512.cpp tonemap_kernels_avx512.cpp shade_kernels_avx512.cpp PROPERTIES COMPILE_OPTIONS "-mavx512f;-mavx512bw;-mavx512dq;-Wno-maybe-uninitialized")

# The OpenImageIO adapter on its own: OpenImageIO brings some 260 shared libraries, a third of
# a second of loading, which only what reads or writes other formats should pay.
add_library(hdrcast_image_io STATIC float_image_io.cpp)
target_link_libraries(hdrcast_image_io PUBLIC hdrcast_core PRIVATE PkgConfig::OIIO hdrcast_warnings)
