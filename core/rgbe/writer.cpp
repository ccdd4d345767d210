// The Radiance writer: scanlines gathered in file order, then new-RLE or flat encoding.
#include "rgbe/writer.h"

#include <fmt/format.h>

#include <cstring>

#include "base/file_bytes.h"
#include "rgbe/encode.h"

namespace hdrcast {
namespace {

constexpr int kMinRun = 4;
constexpr int kMaxRun = 127;
constexpr int kMaxLiteral = 128;

void put(std::vector<uint8_t>& out, std::string_view s) {
  out.insert(out.end(), s.begin(), s.end());
}

// One channel (every 4th byte of `line`) as runs and literals.
void encode_channel(const uint8_t* line, int length, std::vector<uint8_t>& out) {
  auto at = [&](int i) { return line[4 * i]; };
  int i = 0;
  while (i < length) {
    // Find the next run of at least kMinRun equal bytes at or after i.
    int run_start = length, run_length = 0;
    for (int j = i; j < length;) {
      int k = j + 1;
      while (k < length && k - j < kMaxRun && at(k) == at(j)) ++k;
      if (k - j >= kMinRun) {
        run_start = j;
        run_length = k - j;
        break;
      }
      j = k;
    }
    while (i < run_start) {  // the bytes before it as literals
      const int n = std::min(kMaxLiteral, run_start - i);
      out.push_back(uint8_t(n));
      for (int k = 0; k < n; ++k) out.push_back(at(i + k));
      i += n;
    }
    if (run_length > 0) {
      out.push_back(uint8_t(128 + run_length));
      out.push_back(at(run_start));
      i = run_start + run_length;
    }
  }
}

void write_flat(uint8_t* line, int length, bool rle_length, bool escape,
                std::vector<uint8_t>& out) {
  auto misread = [&](const uint8_t* p, int i) {
    const bool repeat_marker = p[0] == 1 && p[1] == 1 && p[2] == 1;
    const bool rle_marker = i == 0 && rle_length && p[0] == 2 && p[1] == 2 && p[2] < 128;
    return repeat_marker || rle_marker;
  };
  for (int i = 0; escape && i < length; ++i) {
    uint8_t* p = line + 4 * i;
    while (misread(p, i)) {  // (1,1,1,E) can become (2,2,2,E-1): an RLE header at i == 0
      if (p[3] >= 2) {       // the same value with mantissas doubled and the exponent one lower
        p[0] = uint8_t(p[0] * 2);
        p[1] = uint8_t(p[1] * 2);
        p[2] = uint8_t(p[2] * 2);
        p[3] = uint8_t(p[3] - 1);
      } else {
        std::memset(p, 0, 4);
      }
    }
  }
  out.insert(out.end(), line, line + 4 * size_t(length));
}

}  // namespace

void write_rgbe(const RgbeImage& image, const RgbeWriteOptions& options,
                std::vector<uint8_t>& out) {
  out.clear();
  put(out, "#?" + options.program + "\n");
  put(out,
      image.format == PixelFormat::xyze ? "FORMAT=32-bit_rle_xyze\n" : "FORMAT=32-bit_rle_rgbe\n");
  if (options.exposure) put(out, fmt::format("EXPOSURE={:.9g}\n", *options.exposure));
  if (!options.software.empty()) put(out, "SOFTWARE=" + options.software + "\n");
  for (const std::string& line : options.extra_header_lines) put(out, line + "\n");
  put(out, "\n");
  put(out, options.orientation.resolution_line(image.width, image.height) + "\n");

  const Orientation& o = options.orientation;
  const int scanlines = o.y_first ? image.height : image.width;
  const int length = o.y_first ? image.width : image.height;
  const bool rle_length = length >= 8 && length <= 0x7fff;
  const bool rle = rle_length && !options.force_flat;
  out.reserve(out.size() + image.pixel_count() * 4 + size_t(scanlines) * 4);
  std::vector<uint8_t> line(size_t(length) * 4);
  for (int j = 0; j < scanlines; ++j) {
    for (int i = 0; i < length; ++i) {
      const auto p = o.display_position(j, i, image.width, image.height);
      std::memcpy(&line[4 * size_t(i)], image.row(p.row) + 4 * size_t(p.col), 4);
    }
    if (!rle) {
      write_flat(line.data(), length, rle_length, options.escape_flat_markers, out);
      continue;
    }
    out.push_back(2);
    out.push_back(2);
    out.push_back(uint8_t(length >> 8));
    out.push_back(uint8_t(length & 0xff));
    for (int c = 0; c < 4; ++c) encode_channel(line.data() + c, length, out);
  }
}

void write_rgbe(const FloatImage& image, const RgbeWriteOptions& options,
                std::vector<uint8_t>& out) {
  RgbeImage encoded;
  encode_rgbe_image(image, encoded, options.exposure.value_or(1.0));
  write_rgbe(encoded, options, out);
}

Result<void> write_rgbe_file(const std::string& path, const FloatImage& image,
                             const RgbeWriteOptions& options) {
  std::vector<uint8_t> bytes;
  write_rgbe(image, options, bytes);
  return write_file_bytes(path, bytes);
}

Result<void> write_rgbe_file(const std::string& path, const RgbeImage& image,
                             const RgbeWriteOptions& options) {
  std::vector<uint8_t> bytes;
  write_rgbe(image, options, bytes);
  return write_file_bytes(path, bytes);
}

}  // namespace hdrcast
