# core: formats and numerics, no threads and no sockets. One folder a part (see docs/ARCHITECTURE.md).
include(${PROJECT_SOURCE_DIR}/cmake/parts.cmake)
set(root ${CMAKE_CURRENT_SOURCE_DIR})
hdrcast_part(base ${root} SOURCES base/color_matrix.cpp base/error.cpp base/exr_header_walk.cpp
  base/file_bytes.cpp base/kernel_isa.cpp
  base/viewer_text.cpp LIBS fmt::fmt)
hdrcast_part(simd ${root})
hdrcast_part(rgbe ${root} DEPENDS base simd SOURCES rgbe/decoder.cpp rgbe/encode.cpp
  rgbe/header.cpp rgbe/kernels_avx2.cpp rgbe/kernels_dispatch.cpp rgbe/kernels_scalar.cpp
  rgbe/kernels_sse2.cpp rgbe/orientation.cpp rgbe/writer.cpp rgbe/xyz_to_rec709.cpp)
hdrcast_part(scene ${root} DEPENDS base rgbe SOURCES scene/scene_library.cpp
  scene/frame_format.cpp scene/frame_sequence.cpp scene/live_param_table.cpp scene/scene.cpp
  scene/soak_bounds.cpp scene/stage_plan.cpp
  LIBS nlohmann_json::nlohmann_json)
hdrcast_part(key ${root} DEPENDS base rgbe simd SOURCES key/key_meter.cpp key/kernels_avx2.cpp
  key/kernels_dispatch.cpp key/kernels_avx512.cpp key/kernels_scalar.cpp key/kernels_sse2.cpp)
hdrcast_part(tonemap ${root} DEPENDS base key rgbe scene simd SOURCES tonemap/effects.cpp
  tonemap/kernels_avx2.cpp tonemap/kernels_dispatch.cpp tonemap/kernels_avx512.cpp
  tonemap/kernels_scalar.cpp tonemap/kernels_sse2.cpp tonemap/tone_mapper.cpp)
hdrcast_part(exposure ${root} DEPENDS key scene tonemap SOURCES exposure/adaptation.cpp
  exposure/exposure_controller.cpp exposure/live_params.cpp)
hdrcast_part(envmap ${root} DEPENDS base rgbe scene simd SOURCES envmap/cube_map.cpp
  envmap/kernels_avx2.cpp envmap/kernels_dispatch.cpp envmap/kernels_avx512.cpp
  envmap/kernels_scalar.cpp envmap/kernels_sse2.cpp envmap/renderer.cpp)
hdrcast_part(generate ${root} DEPENDS base key rgbe scene SOURCES generate/cuts.cpp
  generate/extremes.cpp generate/fit_picture.cpp generate/night_city.cpp generate/orbit.cpp
  generate/procedural_sky.cpp generate/sequence_generator.cpp generate/sky_day.cpp
  generate/strobe.cpp generate/sweep.cpp generate/tunnel_exit.cpp)
hdrcast_part(stability ${root} DEPENDS base exposure rgbe scene tonemap SOURCES
  stability/brightness_change.cpp stability/frequency_response.cpp stability/stability_meter.cpp
  stability/temporal_incoherence.cpp)
hdrcast_part(resize ${root} DEPENDS tonemap SOURCES resize/area_resize.cpp)
hdrcast_part(gain_map ${root} DEPENDS base rgbe tonemap SOURCES gain_map/gain_map.cpp
  gain_map/gain_map_metadata.cpp gain_map/ultrahdr_file.cpp)
# Every part of core, for what uses core as a whole (the server, the tools, the tests).
add_library(hdrcast_core INTERFACE)
target_link_libraries(hdrcast_core INTERFACE hdrcast_base hdrcast_simd hdrcast_rgbe hdrcast_scene
  hdrcast_key hdrcast_tonemap hdrcast_exposure hdrcast_envmap hdrcast_generate hdrcast_stability
  hdrcast_resize hdrcast_gain_map)
# Each SIMD file is compiled for its own instruction set and only called when the CPU has it
# (files with options of their own stay out of unity builds).
# Under AddressSanitizer they leave out the use-after-scope checks: poisoning the stack slot of
# each of their hundreds of vector temporaries made them compile four times as slowly (the AVX-512
# tone map 37 s against 9 s), and they keep no pointer to an object whose scope has ended. Every
# load and store they make through a pointer is still checked.
set(HDRCAST_SIMD_OPTIONS "")
if(HDRCAST_SANITIZE MATCHES "address")
  set(HDRCAST_SIMD_OPTIONS "-fno-sanitize-address-use-after-scope")
endif()
set(HDRCAST_KERNEL_FAMILIES rgbe key tonemap envmap)
foreach(family IN LISTS HDRCAST_KERNEL_FAMILIES)
  set_source_files_properties(${family}/kernels_sse2.cpp PROPERTIES
    COMPILE_OPTIONS "-msse2;${HDRCAST_SIMD_OPTIONS}")
  # AVX2 with FMA, as every AVX2 processor has it (x86-64-v3; cpu_supports asks for both).
  # -ffp-contract=off stays: only an explicit fused_mul_add fuses.
  set_source_files_properties(${family}/kernels_avx2.cpp PROPERTIES
    COMPILE_OPTIONS "-mavx2;-mfma;${HDRCAST_SIMD_OPTIONS}")
  # GCC 12 warns inside its own avx512fintrin.h (the _mm512_undefined_* it passes to masked
  # built-ins), so those files leave that warning out.
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${family}/kernels_avx512.cpp)
    set_source_files_properties(${family}/kernels_avx512.cpp PROPERTIES
      COMPILE_OPTIONS "-mavx512f;-mavx512bw;-mavx512dq;-Wno-maybe-uninitialized;${HDRCAST_SIMD_OPTIONS}")
  endif()
endforeach()
# The tone map's row loops keep more vectors live than there are registers (four chains of a
# long computation); GCC's scheduling before register allocation, pressure-aware, is off by
# default on x86, and with it they spill less: the L1 bench's RGBE rows ran 5 % (AVX2), 3 %
# (AVX-512) and 7 % (SSE2) faster (docs/BENCHMARKS.md). The key's and the decoder's loops gained
# nothing, so they keep the default.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  foreach(isa sse2 avx2 avx512)
    set_property(SOURCE tonemap/kernels_${isa}.cpp APPEND PROPERTY COMPILE_OPTIONS
      -fschedule-insns -fsched-pressure)
  endforeach()
endif()

# The gain map's per-pixel loops select between computed values; GCC if-converts them (and so
# vectorises them) only when floating-point operations may not trap. hdrcast never enables
# floating-point traps.
set_source_files_properties(gain_map/gain_map.cpp PROPERTIES COMPILE_OPTIONS "-fno-trapping-math")

# OpenImageIO in a module of its own, loaded on first use (image_io/openimageio_module.h): it
# brings some 260 shared libraries, 0.4 s of CPU and 110 MB at start-up, which only a command
# that reads PFM or TIFF, writes a float file or describes one should pay. The OpenEXR reader is
# a module of its own too (image_io/openexr_module.h), with OpenEXR and libdeflate only.
# hdrcast_image_io is the loader and PFM.
add_library(hdrcast_openimageio MODULE image_io/openimageio_module.cpp image_io/chromaticities.cpp
  image_io/frame_window_check.cpp image_io/layer_choice.cpp base/color_matrix.cpp
  base/exr_header_walk.cpp)
set_target_properties(hdrcast_openimageio PROPERTIES PREFIX "" OUTPUT_NAME hdrcast-openimageio
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR} CXX_VISIBILITY_PRESET hidden)
target_include_directories(hdrcast_openimageio PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hdrcast_openimageio PRIVATE PkgConfig::OIIO fmt::fmt
  nlohmann_json::nlohmann_json hdrcast_options hdrcast_warnings)
add_library(hdrcast_openexr MODULE image_io/openexr_module.cpp image_io/exr_frame_reader.cpp
  image_io/exr_chunk_reader.cpp image_io/frame_window_check.cpp image_io/layer_choice.cpp
  image_io/half_to_float.cpp image_io/zip_reconstruct.cpp image_io/piz_decode.cpp
  image_io/piz_huffman.cpp image_io/piz_wavelet.cpp image_io/chromaticities.cpp
  base/color_matrix.cpp base/exr_header_walk.cpp base/kernel_isa.cpp base/error.cpp)
set_target_properties(hdrcast_openexr PROPERTIES PREFIX "" OUTPUT_NAME hdrcast-openexr
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR} CXX_VISIBILITY_PRESET hidden)
target_include_directories(hdrcast_openexr PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hdrcast_openexr PRIVATE PkgConfig::OPENEXR PkgConfig::DEFLATE fmt::fmt
  hdrcast_options hdrcast_warnings)
hdrcast_part(image_io ${root} DEPENDS base SOURCES image_io/float_image_io.cpp
  image_io/chromaticities.cpp image_io/layer_choice.cpp image_io/half_to_float.cpp
  image_io/zip_reconstruct.cpp image_io/piz_decode.cpp image_io/piz_huffman.cpp
  image_io/piz_wavelet.cpp)
target_link_libraries(hdrcast_image_io PRIVATE ${CMAKE_DL_LIBS})
target_compile_definitions(hdrcast_image_io PRIVATE
  HDRCAST_OPENIMAGEIO_MODULE_PATH="$<TARGET_FILE:hdrcast_openimageio>"
  HDRCAST_OPENEXR_MODULE_PATH="$<TARGET_FILE:hdrcast_openexr>")
add_dependencies(hdrcast_image_io hdrcast_openimageio hdrcast_openexr)
