// `hdrcast info FILE...`: the header facts and scanline encodings of RGBE files, and the parts,
// layers and channels of float files (OpenEXR, PFM, TIFF), as JSON.
#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "image_io/float_image_io.h"
#include "rgbe/decoder.h"
#include "scene/frame_format.h"

namespace hdrcast {
namespace {

nlohmann::json header_json(const RgbeHeader& h) {
  nlohmann::json j;
  j["program"] = h.program;
  j["format"] = h.format == PixelFormat::xyze ? "32-bit_rle_xyze" : "32-bit_rle_rgbe";
  j["format_line"] = h.format_given;
  j["width"] = h.width;
  j["height"] = h.height;
  j["orientation"] = h.orientation.axes();
  j["resolution_line"] = h.orientation.resolution_line(h.width, h.height);
  j["exposure"] = h.exposure;
  j["exposure_lines"] = h.exposure_lines;
  j["color_correction"] = h.color_correction;
  j["primaries"] = h.primaries;
  j["primaries_given"] = h.primaries_given;
  j["pixel_aspect"] = h.pixel_aspect;
  j["gamma"] = h.gamma ? nlohmann::json(*h.gamma) : nlohmann::json(nullptr);
  j["software"] = h.software;
  j["data_offset"] = h.data_offset;
  return j;
}

}  // namespace

Command add_info_command(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("info", "Header facts of frame files as JSON (one object per file)");
  auto files = std::make_shared<std::vector<std::string>>();
  cmd->add_option("FILE", *files, "Frame files (.hdr, .exr, .pfm, .tif)")->required();
  return {cmd, [files]() {
            auto isa = default_kernel_isa();
            if (!isa) {
              fmt::print(stderr, "hdrcast info: {}\n", isa.error().message);
              return kExitUsage;
            }
            RgbeDecoder decoder(rgbe_kernels(*isa));
            RgbeImage image;
            nlohmann::json out = nlohmann::json::array();
            int failures = 0;
            for (const std::string& path : *files) {
              nlohmann::json j;
              j["file"] = path;
              const auto format = frame_format_of(path);
              if (format && *format != FrameFormat::rgbe) {
                auto described = describe_float_file(path);
                if (!described) {
                  fmt::print(stderr, "hdrcast info: {}\n", described.error().message);
                  j["error"] = described.error().message;
                  j["error_code"] = std::string(to_string(described.error().code));
                  ++failures;
                } else {
                  j.update(nlohmann::json::parse(*described));
                }
                out.push_back(std::move(j));
                continue;
              }
              ScanlineCounts counts;
              auto r = decoder.decode_file(path, image, &counts);
              if (!r) {
                fmt::print(stderr, "hdrcast info: {}\n", r.error().message);
                j["error"] = r.error().message;
                j["error_code"] = std::string(to_string(r.error().code));
                ++failures;
              } else {
                j.update(header_json(*r));
                j["scanlines"] = {{"rle", counts.rle},
                                  {"flat", counts.flat},
                                  {"old_rle", counts.old_rle},
                                  {"literal_markers", counts.literal_markers}};
                j["trailing_bytes"] = counts.trailing_bytes;
              }
              out.push_back(std::move(j));
            }
            fmt::print("{}\n", out.dump(2));
            return failures ? kExitFailure : kExitOk;
          }};
}

}  // namespace hdrcast
