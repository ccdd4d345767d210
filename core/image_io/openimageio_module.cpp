// The OpenImageIO module: float RGB in and out of the formats OpenImageIO knows (PFM and TIFF
// frames, writing, `info`; .exr frames are read by the OpenEXR module). Built as a shared object
// and loaded by float_image_io.cpp when a command first needs it.
#include "image_io/openimageio_module.h"

#include <OpenImageIO/imageio.h>
#include <fmt/format.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "base/exr_header_walk.h"
#include "base/file_extension.h"
#include "image_io/chromaticities.h"
#include "image_io/frame_window_check.h"
#include "image_io/layer_choice.h"

namespace hdrcast {
namespace {

// The file opened by the reader its extension names, and no other: OpenImageIO's open() tries
// every format it has when that one fails, and one of them (the DICOM reader) took 2 GB on a
// fuzzed file named .exr.
std::unique_ptr<OIIO::ImageInput> open_by_extension(const std::string& path, std::string& why) {
  // The reader by its format's name, so that no other reader looks at the file's bytes.
  const std::string ext = lower_extension(path);
  if (ext == ".exr" && !(why = walk_exr_file_headers(path)).empty()) return nullptr;
  const char* format = ext == ".exr"                     ? "openexr"
                       : ext == ".pfm"                   ? "pnm"
                       : ext == ".tif" || ext == ".tiff" ? "tiff"
                       : ext == ".hdr"                   ? "hdr"
                                                         : nullptr;
  auto in = OIIO::ImageInput::create(format ? std::string(format) : path);
  if (!in) {
    why = OIIO::geterror();
    return nullptr;
  }
  OIIO::ImageSpec spec;
  if (!in->open(path, spec)) {
    why = in->geterror();
    return nullptr;
  }
  return in;
}

// The file's chromaticities attribute, when it has one.
std::optional<Chromaticities> chromaticities_of(const OIIO::ImageSpec& spec) {
  Chromaticities c;
  if (!spec.getattribute("chromaticities", OIIO::TypeDesc(OIIO::TypeDesc::FLOAT, 8), c.data()))
    return std::nullopt;
  return c;
}

// Every part's channel names, for choose_channels.
std::vector<std::vector<std::string>> part_channels_of(OIIO::ImageInput& in) {
  std::vector<std::vector<std::string>> out;
  for (int part = 0; in.seek_subimage(part, 0); ++part) out.push_back(in.spec().channelnames);
  return out;
}

// What `hdrcast info` shows of a float file: every part with its windows, channels and their
// types, compression, tiles, chromaticities and pixel aspect, and the channels a frame reads.
int describe_image(const std::string& path, std::string& json_out, std::string& error) {
  std::string why;
  auto in = open_by_extension(path, why);
  if (!in) {
    error = fmt::format("{}: cannot read: {}", path, why);
    return status_of(ErrorCode::format);
  }
  nlohmann::json j;
  j["format"] = in->format_name();
  const auto part_channels = part_channels_of(*in);
  const int parts = int(part_channels.size());
  std::vector<std::string> layers;
  const ChannelChoice choice = choose_channels(part_channels, "", layers);
  nlohmann::json part_list = nlohmann::json::array();
  for (int part = 0; part < parts && in->seek_subimage(part, 0); ++part) {
    const OIIO::ImageSpec& spec = in->spec();
    nlohmann::json p;
    p["name"] = spec.get_string_attribute("oiio:subimagename");
    p["display_window"] = {spec.full_x, spec.full_y, spec.full_width, spec.full_height};
    p["data_window"] = {spec.x, spec.y, spec.width, spec.height};
    nlohmann::json channels = nlohmann::json::array();
    for (int c = 0; c < spec.nchannels; ++c)
      channels.push_back(
          {{"name", spec.channelnames[size_t(c)]}, {"type", spec.channelformat(c).c_str()}});
    p["channels"] = channels;
    p["compression"] = spec.get_string_attribute("compression");
    p["tiles"] = spec.tile_width > 0 ? nlohmann::json({spec.tile_width, spec.tile_height})
                                     : nlohmann::json(nullptr);
    p["pixel_aspect"] = spec.get_float_attribute("PixelAspectRatio", 1.0f);
    if (const auto chroma = chromaticities_of(spec)) {
      p["chromaticities"] = *chroma;
      p["converted_to_rec709"] = !is_rec709(*chroma);
    } else {
      p["chromaticities"] = nullptr;  // Rec.709 is assumed
      p["converted_to_rec709"] = false;
    }
    part_list.push_back(std::move(p));
  }
  j["parts"] = std::move(part_list);
  j["layers"] = layers;
  if (choice.part >= 0 && in->seek_subimage(choice.part, 0)) {
    // The frame form: every float format is played as float RGB, from the samples stored.
    j["reads"] = {{"part", choice.part},
                  {"layer", choice.layer},
                  {"channels", chosen_names(choice, in->spec().channelnames)},
                  {"samples", in->spec().channelformat(choice.index[0]).c_str()},
                  {"frame_form", "float"}};
  } else {
    j["reads"] = nullptr;  // no colour channel: not a frame
  }
  json_out = j.dump();
  return 0;
}

// A frame by OpenImageIO's reader of its format (for .exr, the benchmarks' baseline: frames are
// read by the OpenEXR module).
int read_image(const std::string& path, const FloatReadOptions& options, FloatImage& out,
               FloatFrameInfo& info, std::string& error) {
  std::string why;
  auto in = open_by_extension(path, why);
  if (!in) {
    error = fmt::format("{}: cannot read: {}", path, why);
    return status_of(ErrorCode::format);
  }
  const auto part_channels = part_channels_of(*in);
  const int parts = int(part_channels.size());
  std::vector<std::string> all_layers;
  const ChannelChoice choice = choose_channels(part_channels, options.layer, all_layers);
  if (choice.part < 0) {
    error = no_colour_message(path, options.layer, parts, all_layers);
    return status_of(ErrorCode::format);
  }
  if (!in->seek_subimage(choice.part, 0)) {
    error = fmt::format("{}: part {}: {}", path, choice.part, in->geterror());
    return status_of(ErrorCode::format);
  }
  const OIIO::ImageSpec& spec = in->spec();
  const int64_t full_w = spec.full_width > 0 ? spec.full_width : spec.width;
  const int64_t full_h = spec.full_height > 0 ? spec.full_height : spec.height;
  if (spec.width <= 0 || spec.height <= 0 || spec.depth != 1 || full_w <= 0 || full_h <= 0) {
    error =
        fmt::format("{}: not a 2D image ({} x {} x {})", path, spec.width, spec.height, spec.depth);
    return status_of(ErrorCode::format);
  }
  if (const int refused =
          check_frame_windows(path, full_w, full_h, spec.width, spec.height, options, error))
    return refused;
  const OIIO::TypeDesc stored = spec.channelformat(choice.index[0]);
  if (stored == OIIO::TypeDesc::UINT8 || stored == OIIO::TypeDesc::INT8) {
    error = fmt::format("{}: 8-bit channels ({}); frames are HDR: half, float or 32-bit", path,
                        stored.c_str());
    return status_of(ErrorCode::format);
  }
  // One read of the channel range that holds the three (a layer's channels are adjacent: a
  // Blender layer is A, B, G, R), into a buffer of the data window.
  const int lo = *std::min_element(choice.index, choice.index + 3);
  const int hi = *std::max_element(choice.index, choice.index + 3);
  const int span = hi - lo + 1;
  const size_t data_pixels = size_t(spec.width) * size_t(spec.height);
  std::vector<float> data(data_pixels * size_t(span));
  if (!in->read_image(choice.part, 0, lo, hi + 1, OIIO::TypeDesc::FLOAT, data.data())) {
    error = fmt::format("{}: {}", path, in->geterror());
    return status_of(ErrorCode::format);
  }
  out.resize(int(full_w), int(full_h));
  const bool placed = spec.x != spec.full_x || spec.y != spec.full_y || spec.width != full_w ||
                      spec.height != full_h;
  if (placed) std::fill(out.rgb.begin(), out.rgb.end(), 0.0f);
  for (int y = 0; y < spec.height; ++y) {
    const int64_t oy = int64_t(spec.y) + y - spec.full_y;
    if (oy < 0 || oy >= full_h) continue;
    for (int x = 0; x < spec.width; ++x) {
      const int64_t ox = int64_t(spec.x) + x - spec.full_x;
      if (ox < 0 || ox >= full_w) continue;
      const float* px = &data[(size_t(y) * size_t(spec.width) + size_t(x)) * size_t(span)];
      float* o = &out.rgb[(size_t(oy) * size_t(full_w) + size_t(ox)) * 3];
      for (int c = 0; c < 3; ++c) o[c] = px[choice.index[c] - lo];
    }
  }
  info = FloatFrameInfo{};
  info.layer = choice.layer;
  info.channels = list_of(chosen_names(choice, spec.channelnames));
  info.pixel_type = stored.c_str();
  info.compression = spec.get_string_attribute("compression");
  info.part = choice.part;
  info.parts = parts;
  info.data_window_placed = placed;
  info.pixel_aspect = spec.get_float_attribute("PixelAspectRatio", 1.0f);
  if (const auto chroma = chromaticities_of(spec);
      chroma && !convert_to_rec709(*chroma, path, out, info.primaries_converted, error))
    return status_of(ErrorCode::format);
  return 0;
}

int write_image(const std::string& path, const FloatImage& image, const FloatWriteOptions& options,
                std::string& error) {
  auto file = OIIO::ImageOutput::create(path);
  if (!file) {
    error = fmt::format("{}: no writer for this extension: {}", path, OIIO::geterror());
    return status_of(ErrorCode::usage);
  }
  OIIO::ImageSpec spec(image.width, image.height, 3,
                       options.half ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT);
  if (!options.compression.empty()) spec.attribute("compression", options.compression);
  if (!file->open(path, spec) || !file->write_image(OIIO::TypeDesc::FLOAT, image.rgb.data()) ||
      !file->close()) {
    error = fmt::format("{}: cannot write: {}", path, file->geterror());
    return status_of(ErrorCode::io);
  }
  return 0;
}

const OpenImageIoModule kModule = {kOpenImageIoModuleAbi, read_image, write_image, describe_image,
                                   OIIO_VERSION_STRING};

}  // namespace
}  // namespace hdrcast

extern "C" __attribute__((visibility("default"))) const hdrcast::OpenImageIoModule*
hdrcast_openimageio_module() {
  return &hdrcast::kModule;
}
