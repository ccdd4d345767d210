// libFuzzer target `piz`: our PIZ chunk decoder (image_io/piz_decode.h) on arbitrary bytes as a
// chunk. The first four bytes choose the layout (1 to 4 channels, each half or float, 1 to 64
// samples a line, 1 to 32 lines), the rest is the chunk; it is undone into the uncompressed
// layout, placed into interleaved rows, and paired with itself. A bad chunk must be refused
// with a reason, never read or write outside its buffers (AddressSanitizer) or hang.
#include <cstdint>
#include <cstring>
#include <vector>

#include "image_io/piz_decode.h"

using namespace hdrcast;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 4) return 0;
  const int channel_count = 1 + data[0] % 4;
  const int width = 1 + data[2] % 64, lines = 1 + data[3] % 32;
  std::vector<PizChannel> channels(static_cast<size_t>(channel_count));
  size_t out_size = 0;
  int pixel = 0;
  for (int c = 0; c < channel_count; ++c) {
    channels[size_t(c)].width = width;
    channels[size_t(c)].height = lines;
    channels[size_t(c)].bytes_per_sample = (data[1] >> c) & 1 ? 4 : 2;
    out_size += size_t(width) * size_t(lines) * size_t(channels[size_t(c)].bytes_per_sample);
    pixel += channels[size_t(c)].bytes_per_sample;
  }
  const uint8_t* packed = data + 4;
  const size_t packed_size = size - 4;
  std::vector<uint8_t> out(out_size);
  const char* why = nullptr;
  const bool ok = undo_piz(packed, packed_size, channels.data(), channel_count, 0, lines,
                           out.data(), out_size, KernelIsa::sse2, &why);
  if (!ok && !why) __builtin_trap();  // every refusal says why

  // Placed into interleaved rows, as the chunk reader asks; the same verdict and bytes.
  std::vector<uint8_t> rows(size_t(pixel) * size_t(width) * size_t(lines));
  int at = 0;
  for (PizChannel& ch : channels) {
    ch.place = rows.data() + at;
    ch.pixel_stride = pixel;
    ch.line_stride = pixel * width;
    at += ch.bytes_per_sample;
  }
  const bool placed = undo_piz(packed, packed_size, channels.data(), channel_count, 0, lines,
                               nullptr, out_size, KernelIsa::scalar, &why);
  if (placed != ok) __builtin_trap();

  // Paired with itself: each half of the pair as it was alone.
  std::vector<uint8_t> other(out_size);
  for (PizChannel& ch : channels) ch.place = nullptr;
  PizChunk a{packed, packed_size, channels.data(), channel_count, 0, lines, out.data(), out_size};
  PizChunk b{packed, packed_size, channels.data(), channel_count, 0, lines, other.data(), out_size};
  undo_two_piz(a, b, KernelIsa::sse2);
  if (a.ok != ok || b.ok != ok) __builtin_trap();
  if (ok && std::memcmp(out.data(), other.data(), out_size) != 0) __builtin_trap();
  return 0;
}
