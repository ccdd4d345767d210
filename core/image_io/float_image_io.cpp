// The OpenImageIO adapter: float RGB in and out of any format OpenImageIO knows, and PFM.
#include "image_io/float_image_io.h"

#include <OpenImageIO/imageio.h>
#include <fmt/format.h>

#include <bit>
#include <cstring>
#include <filesystem>
#include <vector>

#include "base/file_bytes.h"

namespace hdrcast {

Result<void> read_float_image(const std::string& path, FloatImage& out) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) return Error{ErrorCode::io, fmt::format("{}: cannot read: {}", path, OIIO::geterror())};
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0 || spec.depth != 1)
    return Error{ErrorCode::format,
                 fmt::format("{}: not a 2D image ({} x {} x {}, {} channels)", path, spec.width,
                             spec.height, spec.depth, spec.nchannels)};
  out.resize(spec.width, spec.height);
  const int channels = std::min(spec.nchannels, 3);
  const OIIO::stride_t xstride = 3 * sizeof(float);
  if (!in->read_image(0, 0, 0, channels, OIIO::TypeDesc::FLOAT, out.rgb.data(), xstride))
    return Error{ErrorCode::format, fmt::format("{}: {}", path, in->geterror())};
  if (channels < 3) {
    for (size_t i = 0; i < out.pixel_count(); ++i) {
      float* p = &out.rgb[3 * i];
      if (channels == 1) p[1] = p[0];
      p[2] = channels == 1 ? p[0] : 0.0f;
    }
  }
  return {};
}

namespace {

// OpenImageIO 2.4 writes only 8-bit PNM, so PFM (three header lines, then little-endian
// float rows from the bottom up, said by a negative scale) is written here.
static_assert(std::endian::native == std::endian::little, "PFM is written little-endian");

Result<void> write_pfm(const std::string& path, const FloatImage& image) {
  std::string head = fmt::format("PF\n{} {}\n-1.0\n", image.width, image.height);
  std::vector<uint8_t> bytes(head.begin(), head.end());
  const size_t row_bytes = size_t(image.width) * 3 * sizeof(float);
  bytes.resize(head.size() + row_bytes * size_t(image.height));
  for (int y = 0; y < image.height; ++y)
    std::memcpy(bytes.data() + head.size() + size_t(image.height - 1 - y) * row_bytes, image.row(y),
                row_bytes);
  return write_file_bytes(path, bytes);
}

}  // namespace

Result<void> write_float_image(const std::string& path, const FloatImage& image) {
  if (std::filesystem::path(path).extension() == ".pfm") return write_pfm(path, image);
  auto file = OIIO::ImageOutput::create(path);
  if (!file)
    return Error{ErrorCode::usage,
                 fmt::format("{}: no writer for this extension: {}", path, OIIO::geterror())};
  OIIO::ImageSpec spec(image.width, image.height, 3, OIIO::TypeDesc::FLOAT);
  if (!file->open(path, spec) || !file->write_image(OIIO::TypeDesc::FLOAT, image.rgb.data()) ||
      !file->close())
    return Error{ErrorCode::io, fmt::format("{}: cannot write: {}", path, file->geterror())};
  return {};
}

std::string openimageio_version() {
  return OIIO_VERSION_STRING;
}

}  // namespace hdrcast
