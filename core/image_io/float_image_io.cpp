// Float images in other formats: PFM written here, OpenEXR frames read by the OpenEXR module,
// the rest through the OpenImageIO module, each loaded the first time a picture needs it
// (openimageio_module.h and openexr_module.h say why).
#include "image_io/float_image_io.h"

#include <dlfcn.h>
#include <fmt/format.h>

#include <bit>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <vector>

#include "base/file_bytes.h"
#include "base/file_extension.h"
#include "image_io/openexr_module.h"
#include "image_io/openimageio_module.h"

namespace hdrcast {
namespace {

// Where a module may be: its environment variable, next to the executable, and where the build
// wrote it (for the test executables in their own folder).
std::vector<std::string> module_candidates(const char* env_name, const char* file,
                                           const char* built) {
  std::vector<std::string> paths;
  if (const char* env = std::getenv(env_name); env && *env) paths.emplace_back(env);
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) paths.push_back((exe.parent_path() / file).string());
  if (built) paths.emplace_back(built);
  return paths;
}

template <class Module>
struct Loaded {
  const Module* module = nullptr;
  std::string error;
};

// The first candidate that loads and is this build's (its entry returns the ABI asked for).
// Never unloaded: OpenImageIO and OpenEXR keep threads and state of their own.
template <class Module>
Loaded<Module> load(const std::vector<std::string>& candidates, const char* symbol, int abi,
                    const char* what) {
  Loaded<Module> l;
  std::string tried;
  for (const std::string& path : candidates) {
    void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
      tried += fmt::format("\n  {}: {}", path, ::dlerror());
      continue;
    }
    using Entry = const Module* (*)();
    const auto entry = reinterpret_cast<Entry>(::dlsym(handle, symbol));
    const Module* m = entry ? entry() : nullptr;
    if (!m || m->abi != abi) {
      tried += fmt::format("\n  {}: not this build's module", path);
      continue;
    }
    l.module = m;
    return l;
  }
  l.error = fmt::format("{} could not be loaded; tried:{}", what, tried);
  return l;
}

#ifndef HDRCAST_OPENIMAGEIO_MODULE_PATH
#define HDRCAST_OPENIMAGEIO_MODULE_PATH nullptr
#endif
#ifndef HDRCAST_OPENEXR_MODULE_PATH
#define HDRCAST_OPENEXR_MODULE_PATH nullptr
#endif

const Loaded<OpenImageIoModule>& loaded_module() {
  static const auto loaded = load<OpenImageIoModule>(
      module_candidates("HDRCAST_OPENIMAGEIO_MODULE", kOpenImageIoModuleFile,
                        HDRCAST_OPENIMAGEIO_MODULE_PATH),
      kOpenImageIoModuleSymbol, kOpenImageIoModuleAbi,
      fmt::format("OpenImageIO support ({})", kOpenImageIoModuleFile).c_str());
  return loaded;
}

const Loaded<OpenExrModule>& loaded_exr_module() {
  static const auto loaded = load<OpenExrModule>(
      module_candidates("HDRCAST_OPENEXR_MODULE", kOpenExrModuleFile, HDRCAST_OPENEXR_MODULE_PATH),
      kOpenExrModuleSymbol, kOpenExrModuleAbi,
      fmt::format("OpenEXR support ({})", kOpenExrModuleFile).c_str());
  return loaded;
}

Error module_error(int status, std::string message) {
  return Error{error_code_of_status(status), std::move(message)};
}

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

namespace {

// A read by `module`'s reader, with the kernel resolved.
template <class Module>
Result<void> read_with(const Loaded<Module>& l, const std::string& path,
                       const FloatReadOptions& options, FloatImage& out, FloatFrameInfo* info) {
  if (!l.module) return Error{ErrorCode::io, fmt::format("{}: cannot read: {}", path, l.error)};
  FloatReadOptions resolved = options;
  if (!resolved.kernel) {
    auto isa = default_kernel_isa();
    if (!isa) return isa.error();
    resolved.kernel = *isa;
  }
  std::string error;
  FloatFrameInfo read_info;
  if (const int code = l.module->read(path, resolved, out, read_info, error); code != 0)
    return module_error(code, std::move(error));
  if (info) *info = std::move(read_info);
  return {};
}

}  // namespace

Result<void> read_float_frame(const std::string& path, const FloatReadOptions& options,
                              FloatImage& out, FloatFrameInfo* info) {
  return lower_extension(path) == ".exr" ? read_with(loaded_exr_module(), path, options, out, info)
                                         : read_with(loaded_module(), path, options, out, info);
}

Result<void> read_float_frame_by_openimageio(const std::string& path,
                                             const FloatReadOptions& options, FloatImage& out,
                                             FloatFrameInfo* info) {
  return read_with(loaded_module(), path, options, out, info);
}

Result<void> read_float_image(const std::string& path, FloatImage& out) {
  return read_float_frame(path, FloatReadOptions{}, out);
}

Result<std::string> describe_float_file(const std::string& path) {
  const auto& l = loaded_module();
  if (!l.module) return Error{ErrorCode::io, fmt::format("{}: cannot read: {}", path, l.error)};
  std::string json, error;
  if (const int code = l.module->describe(path, json, error); code != 0)
    return module_error(code, std::move(error));
  return json;
}

Result<void> write_float_image(const std::string& path, const FloatImage& image,
                               const FloatWriteOptions& options) {
  if (std::filesystem::path(path).extension() == ".pfm") return write_pfm(path, image);
  const auto& l = loaded_module();
  if (!l.module) return Error{ErrorCode::io, fmt::format("{}: cannot write: {}", path, l.error)};
  std::string error;
  if (const int code = l.module->write(path, image, options, error); code != 0)
    return module_error(code, std::move(error));
  return {};
}

std::string openimageio_version() {
  const auto& l = loaded_module();
  return l.module ? l.module->version : "not loaded";
}

std::string openexr_version() {
  const auto& l = loaded_exr_module();
  return l.module ? l.module->version : "not loaded";
}

}  // namespace hdrcast
