// TurboJPEG compression into a preallocated buffer (TJFLAG_NOREALLOC: no allocation per frame).
#include "pipeline/jpeg_encoder.h"

#include <turbojpeg.h>

#include <cstring>

namespace hdrcast {

JpegEncoder::JpegEncoder() : handle_(tjInitCompress()) {}

JpegEncoder::~JpegEncoder() {
  if (buffer_) tjFree(buffer_);
  if (handle_) tjDestroy(handle_);
}

namespace {
bool reserve(unsigned char*& buffer, unsigned long& capacity, int w, int h) {
  const unsigned long need = tjBufSize(w, h, TJSAMP_420);
  if (need == static_cast<unsigned long>(-1)) return false;
  if (need <= capacity) return true;
  if (buffer) tjFree(buffer);
  buffer = tjAlloc(int(need));
  capacity = buffer ? need : 0;
  return buffer != nullptr;
}
}  // namespace

template <class Compress>
Result<void> JpegEncoder::compress(int width, int height, std::vector<uint8_t>& out,
                                   Compress call) {
  if (!handle_) return Error{ErrorCode::io, "TurboJPEG: no compressor"};
  if (!reserve(buffer_, capacity_, width, height))
    return Error{ErrorCode::io, "TurboJPEG: cannot allocate the output"};
  unsigned long size = capacity_;
  if (call(size) != 0)
    return Error{ErrorCode::io, std::string("TurboJPEG: ") + tjGetErrorStr2(handle_)};
  out.resize(size);
  std::memcpy(out.data(), buffer_, size);
  return {};
}

Result<void> JpegEncoder::encode(const Yuv420Image& f, int quality, std::vector<uint8_t>& out) {
  const unsigned char* planes[3] = {f.y.data(), f.u.data(), f.v.data()};
  const int strides[3] = {f.width, f.chroma_width(), f.chroma_width()};
  return compress(f.width, f.height, out, [&](unsigned long& size) {
    return tjCompressFromYUVPlanes(handle_, planes, f.width, strides, f.height, TJSAMP_420,
                                   &buffer_, &size, quality, TJFLAG_NOREALLOC | TJFLAG_FASTDCT);
  });
}

Result<void> JpegEncoder::encode_rgbx(const uint8_t* rgbx, int width, int height, int quality,
                                      std::vector<uint8_t>& out) {
  return compress(width, height, out, [&](unsigned long& size) {
    return tjCompress2(handle_, rgbx, width, width * 4, height, TJPF_RGBX, &buffer_, &size,
                       TJSAMP_420, quality, TJFLAG_NOREALLOC | TJFLAG_FASTDCT);
  });
}

Result<void> JpegEncoder::encode_grey(const uint8_t* plane, int width, int height, int quality,
                                      std::vector<uint8_t>& out) {
  return compress(width, height, out, [&](unsigned long& size) {
    return tjCompress2(handle_, plane, width, width, height, TJPF_GRAY, &buffer_, &size,
                       TJSAMP_GRAY, quality, TJFLAG_NOREALLOC | TJFLAG_FASTDCT);
  });
}

}  // namespace hdrcast
