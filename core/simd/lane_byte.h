// Byte c of each 32-bit lane on any lane type: one byte shuffle where the lanes have one.
#pragma once

#include "simd/isa_namespace.h"

namespace hdrcast {
inline namespace HDRCAST_ISA_NAMESPACE {
namespace {

// Byte c (0..3) of each 32-bit lane of x, zero-extended: V::lane_byte (one vpshufb) for bytes 1
// to 3 where V has it, else a shift and a mask; byte 0 is the mask alone.
template <class V>
__attribute__((always_inline)) inline typename V::I byte_of_lanes(typename V::I x, int c) {
  if constexpr (requires { V::lane_byte(x, c); }) {
    if (c != 0) return V::lane_byte(x, c);
  }
  return V::andi(c == 0 ? x : V::srl(x, 8 * c), V::seti(0xff));
}

}  // namespace
}  // namespace HDRCAST_ISA_NAMESPACE
}  // namespace hdrcast
