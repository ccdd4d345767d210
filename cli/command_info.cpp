// `hdrcast info FILE...`: the header facts and scanline encodings of RGBE files, as JSON.
#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "rgbe/decoder.h"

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
      app.add_subcommand("info", "Header facts of RGBE files as JSON (one object per file)");
  auto files = std::make_shared<std::vector<std::string>>();
  cmd->add_option("FILE", *files, "RGBE (.hdr) files")->required();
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
              ScanlineCounts counts;
              auto r = decoder.decode_file(path, image, &counts);
              nlohmann::json j;
              j["file"] = path;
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
