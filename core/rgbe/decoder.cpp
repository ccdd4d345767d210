// The RGBE decoder: header, per-scanline choice of flat, old RLE or new RLE, and orientation.
#include "rgbe/decoder.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#if defined(__x86_64__) || defined(__i386__)
#include <x86intrin.h>
#endif

#include "base/file_bytes.h"
#include "rgbe/xyz_to_rec709.h"

namespace hdrcast {
namespace {

constexpr int kMinRleLength = 8;             // Radiance's MINELEN
constexpr int kMaxRleLength = 0x7fff;        // Radiance's MAXELEN
constexpr int kPlaneSlack = kRleStoreSlack;  // room for the kernels' whole-vector stores

// The fewest bytes any encoding needs for a scanline of `length` pixels: old RLE, one real
// pixel and then repeat pixels of 255 << 8k each. Guards against decompression bombs.
size_t min_scanline_bytes(int length) {
  size_t bytes = 4;
  uint64_t covered = 1;
  while (covered < uint64_t(length)) {
    covered = covered * 256;  // each further repeat pixel multiplies the reach by 256
    bytes += 4;
  }
  return bytes;
}

const char* channel_name(int c) {
  static const char* const names[] = {"R", "G", "B", "E"};
  return names[c];
}

// A flat scanline whose file ends before its pixel `x`.
Error file_ends_in_scanline(std::string_view source, int j, size_t at, ptrdiff_t x, int length) {
  const std::string what = fmt::format("{}: scanline {} (byte {}): file ends at pixel {} of {}",
                                       source, j, at, x, length);
  return Error{ErrorCode::truncated, what};
}

// A cheap steady tick count for RleLoopChoice: the time-stamp counter where there is one.
uint64_t ticks() {
#if defined(__x86_64__) || defined(__i386__)
  return __rdtsc();
#else
  return uint64_t(std::chrono::steady_clock::now().time_since_epoch().count());
#endif
}

void reverse_pixels(uint8_t* line, int length) {
  uint32_t* p = reinterpret_cast<uint32_t*>(line);
  std::reverse(p, p + length);
}

}  // namespace

std::string_view to_string(RgbeConvention c) {
  return c == RgbeConvention::radiance ? "radiance" : "rgbe";
}

RgbeToFloatParams rgbe_float_params(const RgbeHeader& header, const FloatDecodeOptions& options) {
  RgbeToFloatParams p;
  p.mantissa_offset = options.convention == RgbeConvention::radiance ? 0.5f : 0.0f;
  if (!options.raw) {
    for (int c = 0; c < 3; ++c) {
      // Radiance: true value = file value / (EXPOSURE * COLORCORR), cumulative.
      p.scale[c] = float(1.0 / (header.exposure * header.color_correction[c]));
      if (p.scale[c] != 1.0f) p.scaled = true;
    }
  }
  return p;
}

void rgbe_image_to_float(const RgbeImage& in, const RgbeToFloatParams& params,
                         const RgbeKernels& kernels, FloatImage& out) {
  out.resize(in.width, in.height);
  for (int y = 0; y < in.height; ++y) {
    kernels.rgbe_to_float(in.row(y), out.row(y), in.width, params);
    if (in.format == PixelFormat::xyze) xyz_to_rec709_in_place(out.row(y), size_t(in.width));
  }
}

RgbeDecoder::RgbeDecoder(const RgbeKernels& kernels, DecodeLimits limits)
    : kernels_(kernels), limits_(limits) {}

size_t RgbeDecoder::max_file_bytes() const {
  // Worst case RLE: 129 bytes per 128 literals per channel, 4 bytes a scanline, plus header.
  return kMaxHeaderBytes + kMaxHeaderLineBytes + size_t(limits_.max_pixels) * 4 * 129 / 128 +
         size_t(std::max(limits_.max_width, limits_.max_height)) * 8 + (1u << 20);
}

Result<RgbeHeader> RgbeDecoder::decode(std::span<const uint8_t> file, std::string_view source,
                                       RgbeImage& out, ScanlineCounts* counts) {
  return decode_impl(file, source, Target::rgbe, &out, nullptr, {}, counts);
}

Result<RgbeHeader> RgbeDecoder::decode(std::span<const uint8_t> file, std::string_view source,
                                       FloatImage& out, const FloatDecodeOptions& options,
                                       ScanlineCounts* counts) {
  return decode_impl(file, source, Target::float_rgb, nullptr, &out, options, counts);
}

Result<RgbeHeader> RgbeDecoder::decode_file(const std::string& path, RgbeImage& out,
                                            ScanlineCounts* counts) {
  if (auto r = read_file_bytes(path, file_buffer_, max_file_bytes()); !r) return r.error();
  return decode(file_buffer_, path, out, counts);
}

Result<RgbeHeader> RgbeDecoder::decode_file(const std::string& path, FloatImage& out,
                                            const FloatDecodeOptions& options,
                                            ScanlineCounts* counts) {
  if (auto r = read_file_bytes(path, file_buffer_, max_file_bytes()); !r) return r.error();
  return decode(file_buffer_, path, out, options, counts);
}

Result<RgbeHeader> RgbeDecoder::decode_impl(std::span<const uint8_t> file, std::string_view source,
                                            Target target, RgbeImage* rgbe_out,
                                            FloatImage* float_out,
                                            const FloatDecodeOptions& options,
                                            ScanlineCounts* counts_out) {
  auto parsed = parse_rgbe_header(file, source, limits_);
  if (!parsed) return parsed.error();
  const RgbeHeader& h = *parsed;
  const int scanlines = h.scanline_count();
  const int length = h.scanline_length();

  const size_t available = file.size() - h.data_offset;
  const size_t needed = size_t(scanlines) * min_scanline_bytes(length);
  if (available < needed)
    return Error{
        ErrorCode::truncated,
        fmt::format("{}: byte {}: {} x {} needs at least {} bytes of scanlines, the file has "
                    "{} (truncated, or a decompression bomb)",
                    source, h.data_offset, h.width, h.height, needed, available)};

  planes_.resize(4 * size_t(length + kPlaneSlack));
  line_.resize(size_t(length) * 4);
  const RgbeToFloatParams params = rgbe_float_params(h, options);
  const bool transposed = !h.orientation.y_first;

  RgbeImage* rgbe_target = rgbe_out;
  if (transposed) {
    file_order_.resize(length, scanlines);  // one row per file scanline
    rgbe_target = &file_order_;
  } else if (rgbe_out) {
    rgbe_out->resize(h.width, h.height);
    rgbe_out->format = h.format;
  }
  if (float_out && !transposed) float_out->resize(h.width, h.height);

  ScanlineCounts counts;
  // Exactly 4 bytes a pixel: no scanline can hold an old-RLE repeat (see the class comment).
  const bool markers_are_pixels = available == size_t(scanlines) * size_t(length) * 4;
  const uint8_t* const begin = file.data();
  const uint8_t* const end = begin + file.size();
  const uint8_t* pos = begin + h.data_offset;
  // Rows that land in the frame as they are, read next by another stage: streaming stores
  // (RgbeKernels::interleave_planes_streaming), fenced on every way out of here.
  const bool streaming = target == Target::rgbe && !transposed && !h.orientation.x_negative;
  struct FenceOnExit {
    bool on;
    ~FenceOnExit() {
      if (on) fence_streaming_stores();
    }
  } fence{streaming};
  for (int j = 0; j < scanlines; ++j) {
    // Rows land in display order directly unless the file stores columns.
    const int row = transposed ? j : (h.orientation.y_negative ? j : h.height - 1 - j);
    uint8_t* line = (target == Target::rgbe || transposed) ? rgbe_target->row(row) : line_.data();
    if (auto r = decode_scanline(pos, begin, end, source, j, length, line, markers_are_pixels,
                                 streaming, counts);
        !r)
      return r.error();
    if (transposed) continue;
    if (h.orientation.x_negative) reverse_pixels(line, length);
    if (target == Target::float_rgb) {
      float* dst = float_out->row(row);
      kernels_.rgbe_to_float(line, dst, length, params);
      if (h.format == PixelFormat::xyze) xyz_to_rec709_in_place(dst, size_t(length));
    }
  }
  counts.trailing_bytes = size_t(end - pos);

  if (transposed) {
    // X-first files store columns: place each file pixel where pix2loc says.
    RgbeImage display_storage;
    RgbeImage& display = rgbe_out ? *rgbe_out : display_storage;
    display.resize(h.width, h.height);
    display.format = h.format;
    for (int j = 0; j < scanlines; ++j) {
      const uint8_t* src = file_order_.row(j);
      for (int i = 0; i < length; ++i) {
        const auto p = h.orientation.display_position(j, i, h.width, h.height);
        std::memcpy(display.row(p.row) + 4 * size_t(p.col), src + 4 * size_t(i), 4);
      }
    }
    if (float_out) rgbe_image_to_float(display, params, kernels_, *float_out);
  }
  if (counts_out) *counts_out = counts;
  return parsed;
}

Result<void> RgbeDecoder::decode_scanline(const uint8_t*& pos, const uint8_t* begin,
                                          const uint8_t* end, std::string_view source, int j,
                                          int length, uint8_t* line, bool markers_are_pixels,
                                          bool streaming, ScanlineCounts& counts) {
  const size_t at = size_t(pos - begin);
  if (length < kMinRleLength || length > kMaxRleLength)
    return decode_flat(pos, begin, end, source, j, length, line, markers_are_pixels, counts);
  if (end - pos < 4)
    return Error{
        ErrorCode::truncated,
        fmt::format("{}: scanline {} (byte {}): file ends before the scanline", source, j, at)};
  if (pos[0] != 2 || pos[1] != 2 || pos[2] >= 128)
    return decode_flat(pos, begin, end, source, j, length, line, markers_are_pixels, counts);

  const int declared = (pos[2] << 8) | pos[3];
  if (declared != length)
    return Error{
        ErrorCode::corrupt,
        fmt::format("{}: scanline {} (byte {}): RLE scanline declares {} pixels, the picture "
                    "has {} per scanline",
                    source, j, at, declared, length)};
  pos += 4;
  const size_t stride = size_t(length + kPlaneSlack);
  for (int c = 0; c < 4; ++c) {
    RleFault fault;
    const RleLoopChoice::Pick pick = rle_loops_.pick(j, c);
    const auto expand =
        pick.branch_free ? kernels_.expand_rle_channel_branch_free : kernels_.expand_rle_channel;
    const uint64_t start = pick.timed ? ticks() : 0;
    const uint8_t* next = expand(pos, end, planes_.data() + c * stride, length, &fault);
    if (pick.timed) rle_loops_.record(c, pick.branch_free, ticks() - start);
    if (next == nullptr) {
      const size_t code_at = size_t(pos - begin) + size_t(fault.offset);
      const int left = length - fault.position;
      std::string what;
      ErrorCode code = ErrorCode::corrupt;
      switch (fault.kind) {
        case RleFault::Kind::truncated:
          code = ErrorCode::truncated;
          what = fmt::format("file ends inside channel {} at pixel {} of {}", channel_name(c),
                             fault.position, length);
          break;
        case RleFault::Kind::zero_count:
          what = fmt::format("code 0 (an empty run) in channel {} at pixel {}", channel_name(c),
                             fault.position);
          break;
        case RleFault::Kind::run_past_end:
          what = fmt::format("run of {} passes the end of channel {}, {} left", fault.count,
                             channel_name(c), left);
          break;
        case RleFault::Kind::literal_past_end:
          what = fmt::format("literal of {} passes the end of channel {}, {} left", fault.count,
                             channel_name(c), left);
          break;
        case RleFault::Kind::none:
          break;
      }
      return Error{code, fmt::format("{}: scanline {} (byte {}): {}", source, j, code_at, what)};
    }
    pos = next;
  }
  const uint8_t* p = planes_.data();
  (streaming ? kernels_.interleave_planes_streaming : kernels_.interleave_planes)(
      p, p + stride, p + 2 * stride, p + 3 * stride, line, length);
  ++counts.rle;
  return {};
}

Result<void> RgbeDecoder::decode_flat(const uint8_t*& pos, const uint8_t* begin, const uint8_t* end,
                                      std::string_view source, int j, int length, uint8_t* line,
                                      bool markers_are_pixels, ScanlineCounts& counts) {
  const uint8_t* const start = pos;
  const size_t literal_bytes = 4 * size_t(length);
  if (!markers_are_pixels) {
    auto r = decode_old_rle(pos, begin, end, source, j, length, line, counts);
    // Only an impossible repeat (corrupt) may be a literal pixel; running out of bytes is not.
    if (r.ok() || r.error().code != ErrorCode::corrupt) return r;
    if (size_t(end - start) < literal_bytes)
      return Error{ErrorCode::corrupt,
                   fmt::format("{}; the {} bytes from the scanline's start (byte {}) are too few "
                               "to read it as {} literal pixels",
                               r.error().message, end - start, start - begin, length)};
    pos = start;
  } else if (size_t(end - pos) < literal_bytes) {
    return file_ends_in_scanline(source, j, size_t(pos - begin), (end - pos) / 4, length);
  }
  const int plain = kernels_.copy_until_repeat_marker(pos, line, length);
  if (plain < length) {
    std::memcpy(line + 4 * size_t(plain), pos + 4 * size_t(plain), 4 * size_t(length - plain));
    ++counts.literal_markers;
  }
  pos += literal_bytes;
  ++counts.flat;
  return {};
}

Result<void> RgbeDecoder::decode_old_rle(const uint8_t*& pos, const uint8_t* begin,
                                         const uint8_t* end, std::string_view source, int j,
                                         int length, uint8_t* line, ScanlineCounts& counts) {
  bool repeats = false;
  int x = 0;
  int shift = 0;  // consecutive repeat pixels count in ever higher bytes
  while (x < length) {
    const int available = int(std::min<ptrdiff_t>((end - pos) / 4, length - x));
    if (available == 0) return file_ends_in_scanline(source, j, size_t(pos - begin), x, length);
    const int copied = kernels_.copy_until_repeat_marker(pos, line + 4 * size_t(x), available);
    pos += 4 * size_t(copied);
    x += copied;
    if (copied > 0) shift = 0;
    if (x == length) break;
    if (copied == available) continue;  // out of data: reported at the top of the loop
    // pos is an old-RLE repeat pixel (1, 1, 1, n): repeat the previous pixel n << shift times.
    const size_t at = size_t(pos - begin);
    // Saturates: any count past 2^40 is past the end of any scanline anyway.
    const uint64_t n = pos[3] == 0   ? 0
                       : shift >= 32 ? uint64_t(1) << 40
                                     : uint64_t(pos[3]) << shift;
    if (x == 0)
      return Error{ErrorCode::corrupt,
                   fmt::format("{}: scanline {} (byte {}): repeat pixel at the start of the "
                               "scanline has no pixel to repeat",
                               source, j, at)};
    if (n > uint64_t(length - x))
      return Error{ErrorCode::corrupt,
                   fmt::format("{}: scanline {} (byte {}): repeat of {} passes the end of the "
                               "scanline, {} left",
                               source, j, at, n, length - x)};
    uint8_t* dst = line + 4 * size_t(x);
    for (uint64_t k = 0; k < n; ++k) std::memcpy(dst + 4 * k, dst - 4, 4);
    x += int(n);
    shift += 8;
    pos += 4;
    repeats = true;
  }
  if (repeats) {
    ++counts.old_rle;
  } else {
    ++counts.flat;
  }
  return {};
}

}  // namespace hdrcast
