# hdrcast_bench: Google Benchmark micro-benchmarks of each kernel, per instruction set.
add_executable(hdrcast_bench
  rgbe_kernels_bench.cpp
  rgbe_decode_bench.cpp
  tonemap_kernels_bench.cpp
)
target_link_libraries(hdrcast_bench PRIVATE hdrcast_core benchmark::benchmark_main hdrcast_warnings)
