// The OpenImageIO module: float RGB in and out of any format OpenImageIO knows. Built as a
// shared object and loaded by float_image_io.cpp when a command first needs it.
#include "image_io/openimageio_module.h"

#include <OpenImageIO/imageio.h>
#include <fmt/format.h>

#include <algorithm>

namespace hdrcast {
namespace {

int read_image(const std::string& path, FloatImage& out, std::string& error) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) {
    error = fmt::format("{}: cannot read: {}", path, OIIO::geterror());
    return status_of(ErrorCode::io);
  }
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0 || spec.depth != 1) {
    error = fmt::format("{}: not a 2D image ({} x {} x {}, {} channels)", path, spec.width,
                        spec.height, spec.depth, spec.nchannels);
    return status_of(ErrorCode::format);
  }
  out.resize(spec.width, spec.height);
  const int channels = std::min(spec.nchannels, 3);
  const OIIO::stride_t xstride = 3 * sizeof(float);
  if (!in->read_image(0, 0, 0, channels, OIIO::TypeDesc::FLOAT, out.rgb.data(), xstride)) {
    error = fmt::format("{}: {}", path, in->geterror());
    return status_of(ErrorCode::format);
  }
  if (channels < 3) {
    for (size_t i = 0; i < out.pixel_count(); ++i) {
      float* p = &out.rgb[3 * i];
      if (channels == 1) p[1] = p[0];
      p[2] = channels == 1 ? p[0] : 0.0f;
    }
  }
  return 0;
}

int write_image(const std::string& path, const FloatImage& image, std::string& error) {
  auto file = OIIO::ImageOutput::create(path);
  if (!file) {
    error = fmt::format("{}: no writer for this extension: {}", path, OIIO::geterror());
    return status_of(ErrorCode::usage);
  }
  OIIO::ImageSpec spec(image.width, image.height, 3, OIIO::TypeDesc::FLOAT);
  if (!file->open(path, spec) || !file->write_image(OIIO::TypeDesc::FLOAT, image.rgb.data()) ||
      !file->close()) {
    error = fmt::format("{}: cannot write: {}", path, file->geterror());
    return status_of(ErrorCode::io);
  }
  return 0;
}

const OpenImageIoModule kModule = {kOpenImageIoModuleAbi, read_image, write_image,
                                   OIIO_VERSION_STRING};

}  // namespace
}  // namespace hdrcast

extern "C" __attribute__((visibility("default"))) const hdrcast::OpenImageIoModule*
hdrcast_openimageio_module() {
  return &hdrcast::kModule;
}
