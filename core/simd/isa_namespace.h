// The namespace of code compiled once per instruction set (lane types, kernel bodies): named
// after the instruction set the including file is compiled for, and inline, so the kernels use
// its names as if in hdrcast. Each kernel file's inline functions then have names of their own
// ISA, and the linker never merges an AVX-512 copy with an SSE2 one (the ODR problem an unnamed
// namespace would solve by giving every file a private copy of every helper).
#pragma once

#if defined(__AVX512F__)
#define HDRCAST_ISA_NAMESPACE isa_avx512
#elif defined(__AVX2__)
#define HDRCAST_ISA_NAMESPACE isa_avx2
#else
// x86-64's baseline (SSE2): the scalar and SSE2 kernel files and every other file.
#define HDRCAST_ISA_NAMESPACE isa_baseline
#endif
