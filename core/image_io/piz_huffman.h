// The Huffman decoding of OpenEXR's PIZ compression: a canonical code of up to 58 bits over the
// 16-bit values plus a run symbol (the largest in the table: the 8 bits after it repeat the value
// before it that many times more), its code lengths packed in 6 bits with runs of zeros, the data
// most significant bit first. Two symbols a table look-up where both fit in 12 bits.
#pragma once

#include <cstddef>
#include <cstdint>

// A function the compiler may not specialise for its arguments. The PIZ decoders take their
// thread's buffers as arguments so their addresses stay in registers; GCC otherwise made copies
// of the functions for the one thread-local they are called with, and fetched its address anew
// (a call, in a loaded module) inside the loops. Clang does not do that with noinline alone.
#if defined(__clang__)
#define HDRCAST_NOT_SPECIALISED __attribute__((noinline))
#else
#define HDRCAST_NOT_SPECIALISED __attribute__((noipa))
#endif

namespace hdrcast {

// Decodes the Huffman block at `data` (`size` bytes: the 20-byte header, the packed code
// lengths, the bits) to exactly `count` values at `out`, every bit used. False with `why` set (a
// static string) for a block that is cut short, a code table that is not a complete prefix code,
// a code or run beyond the values expected, too few values or bits left over. Never reads outside
// `data` or writes outside `out`.
bool decode_piz_huffman(const uint8_t* data, size_t size, uint16_t* out, size_t count,
                        const char** why);

// A block for decode_two_piz_huffman: what decode_piz_huffman takes, and what it returns.
struct PizHuffmanBlock {
  const uint8_t* data = nullptr;
  size_t size = 0;
  uint16_t* out = nullptr;
  size_t count = 0;
  bool ok = false;
  const char* why = nullptr;
};

// Two blocks at once, each as decode_piz_huffman would: a Huffman decoder waits on each look-up
// for the one before, and two blocks' look-ups side by side keep the CPU twice as busy.
void decode_two_piz_huffman(PizHuffmanBlock& a, PizHuffmanBlock& b);

}  // namespace hdrcast
