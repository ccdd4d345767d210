# Code generation options as an INTERFACE target: strict floating point and sanitizers.
add_library(hdrcast_options INTERFACE)
# Bit-identical kernels need the compiler not to fuse a*b+c on its own.
target_compile_options(hdrcast_options INTERFACE -ffp-contract=off -fno-math-errno)
if(HDRCAST_SANITIZE)
  # Line tables (-g1) are all a sanitizer report needs for file:line, and they compile in
  # about two thirds of the time of full debug information (-g) here.
  # -O1 builds the sanitized trees in about two thirds of -O2's time (the SIMD kernels and the
  # files that include cpp-httplib the most), and their tests run nearly as fast.
  string(REPLACE "-g" "-g1" CMAKE_CXX_FLAGS_RELWITHDEBINFO "${CMAKE_CXX_FLAGS_RELWITHDEBINFO}")
  string(REPLACE "-O2" "-O1" CMAKE_CXX_FLAGS_RELWITHDEBINFO "${CMAKE_CXX_FLAGS_RELWITHDEBINFO}")
  target_compile_options(hdrcast_options INTERFACE -fsanitize=${HDRCAST_SANITIZE} -fno-omit-frame-pointer -g1)
  target_link_options(hdrcast_options INTERFACE -fsanitize=${HDRCAST_SANITIZE})
  if(HDRCAST_SANITIZE MATCHES "undefined")
    target_compile_options(hdrcast_options INTERFACE -fno-sanitize-recover=undefined)
  endif()
endif()
# Fuzzing: every object gets libFuzzer's coverage instrumentation; the targets link its main.
if(HDRCAST_FUZZ)
  target_compile_options(hdrcast_options INTERFACE -fsanitize=fuzzer-no-link)
endif()
