// The interface between hdrcast and its OpenImageIO module (hdrcast-openimageio.so), which is
// loaded on first use: OpenImageIO brings some 260 shared libraries, 0.4 s of CPU and 110 MB
// of memory at start-up, which only a command that reads or writes another format should pay.
// The module is built with hdrcast, by the same compiler, so C++ types cross the boundary.
#pragma once

#include <string>

#include "base/error.h"
#include "base/image.h"
#include "image_io/float_image_io.h"

namespace hdrcast {

struct OpenImageIoModule {
  int abi;  // kOpenImageIoModuleAbi
  // 0 on success, else status_of(code) with the message in `error`. By OpenImageIO's reader of
  // the format: frames of .exr are read by the OpenEXR module (openexr_module.h).
  int (*read)(const std::string& path, const FloatReadOptions& options, FloatImage& out,
              FloatFrameInfo& info, std::string& error);
  int (*write)(const std::string& path, const FloatImage& image, const FloatWriteOptions& options,
               std::string& error);
  // A JSON object of the file's parts, layers and what a frame reads (float_image_io.h).
  int (*describe)(const std::string& path, std::string& json, std::string& error);
  const char* version;
};

constexpr int kOpenImageIoModuleAbi = 7;
constexpr int status_of(ErrorCode code) {
  return int(code) + 1;
}
constexpr ErrorCode error_code_of_status(int status) {
  return ErrorCode(status - 1);
}
constexpr const char* kOpenImageIoModuleSymbol = "hdrcast_openimageio_module";
constexpr const char* kOpenImageIoModuleFile = "hdrcast-openimageio.so";

}  // namespace hdrcast
