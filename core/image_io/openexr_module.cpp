// The OpenEXR module's entry point (openexr_module.h).
#include "image_io/openexr_module.h"

#include <OpenEXR/OpenEXRConfig.h>

#include "image_io/exr_frame_reader.h"

namespace hdrcast {
namespace {

const OpenExrModule kModule = {kOpenExrModuleAbi, read_exr_frame, OPENEXR_VERSION_STRING};

}  // namespace
}  // namespace hdrcast

extern "C" __attribute__((visibility("default"))) const hdrcast::OpenExrModule*
hdrcast_openexr_module() {
  return &hdrcast::kModule;
}
