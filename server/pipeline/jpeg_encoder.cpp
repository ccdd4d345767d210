// TurboJPEG compression into a preallocated buffer (TJFLAG_NOREALLOC: no allocation per frame).
#include "pipeline/jpeg_encoder.h"

#include <turbojpeg.h>

#include <algorithm>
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
  // TurboJPEG reads its luma plane at an even width and height for 4:2:0: an odd frame's last
  // column or row goes twice, from a copy, rather than TurboJPEG reading past the plane.
  const uint8_t* luma = f.y.data();
  int luma_stride = f.width;
  if (f.width % 2 || f.height % 2) {
    const size_t w = size_t(f.width), h = size_t(f.height);
    const size_t pw = w + w % 2, ph = h + h % 2;
    padded_luma_.resize(pw * ph);
    for (size_t r = 0; r < ph; ++r) {
      uint8_t* dst = padded_luma_.data() + r * pw;
      std::memcpy(dst, luma + std::min(r, h - 1) * w, w);
      if (pw > w) dst[w] = dst[w - 1];
    }
    luma = padded_luma_.data();
    luma_stride = int(pw);
  }
  const unsigned char* planes[3] = {luma, f.u.data(), f.v.data()};
  const int strides[3] = {luma_stride, f.chroma_width(), f.chroma_width()};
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
