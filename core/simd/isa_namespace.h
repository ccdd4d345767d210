// The namespace of code compiled once per instruction set (lane types, kernel bodies): named
// after the instruction set the including file is compiled for, and inline, so the kernels use
// its names as if in hdrcast, and a profile names the ISA of each symbol. Inside it the headers
// keep an unnamed namespace: internal linkage is what stops the linker from keeping one AVX-512
// copy of a helper for an SSE2 file, and it is also what GCC's inliner needs. With the ISA
// namespace alone (external linkage) the AVX-512 tone-map file grew by 6 % of out-of-line
// helpers and AVX2's fast YUV row ran 4 % slower (docs/benchmarks/2026-12-24-one-definition.md).
#pragma once

#if defined(__AVX512F__)
#define HDRCAST_ISA_NAMESPACE isa_avx512
#elif defined(__AVX2__)
#define HDRCAST_ISA_NAMESPACE isa_avx2
#else
// x86-64's baseline (SSE2): the scalar and SSE2 kernel files and every other file.
#define HDRCAST_ISA_NAMESPACE isa_baseline
#endif
