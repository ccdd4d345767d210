// The interface between hdrcast and its OpenEXR module (hdrcast-openexr.so): the .exr frame
// reader, loaded on first use with OpenEXR and libdeflate (10 shared libraries) and not
// OpenImageIO's 260, so a process that plays OpenEXR frames starts in milliseconds.
#pragma once

#include <string>

#include "base/image.h"
#include "image_io/float_image_io.h"

namespace hdrcast {

struct OpenExrModule {
  int abi;  // kOpenExrModuleAbi
  // As OpenImageIoModule::read (openimageio_module.h): 0, or status_of(code) with the message.
  int (*read)(const std::string& path, const FloatReadOptions& options, FloatImage& out,
              FloatFrameInfo& info, std::string& error);
  const char* version;  // OpenEXR's
};

constexpr int kOpenExrModuleAbi = 3;
constexpr const char* kOpenExrModuleSymbol = "hdrcast_openexr_module";
constexpr const char* kOpenExrModuleFile = "hdrcast-openexr.so";

}  // namespace hdrcast
