// `hdrcast decode FILE --out OUT`: decodes with our reader and writes a float image.
#include <fmt/format.h>

#include <filesystem>

#include "commands.h"
#include "image_io/float_image_io.h"
#include "rgbe/decoder.h"
#include "rgbe/writer.h"

namespace hdrcast {

Command add_decode_command(CLI::App& app) {
  struct Options {
    std::string file, out, convention = "radiance", kernel = "auto", compression;
    bool raw = false, half = false;
  };
  auto o = std::make_shared<Options>();
  auto* cmd = app.add_subcommand(
      "decode",
      "Decode an RGBE file and write it as float (.pfm, .exr, .tif via OpenImageIO; "
      ".hdr re-encoded by our writer)");
  cmd->add_option("FILE", o->file, "RGBE (.hdr) file")->required();
  cmd->add_option("--out", o->out, "Output file; its extension picks the format")->required();
  cmd->add_option("--convention", o->convention,
                  "radiance: (m+0.5)/256*2^(E-128); rgbe: m/256*2^(E-128)")
      ->check(CLI::IsMember({"radiance", "rgbe"}));
  cmd->add_flag("--raw", o->raw, "Keep file values (do not divide out EXPOSURE and COLORCORR)");
  cmd->add_flag("--half", o->half, "Half channels (.exr, .tif), as renderers write them");
  cmd->add_option("--compression", o->compression,
                  "OpenEXR or TIFF compression as OpenImageIO names it (zip, zips, piz, dwaa, "
                  "dwab, pxr24, b44, rle, none; default: OpenImageIO's)");
  cmd->add_option("--kernel", o->kernel,
                  "auto, scalar, sse2, avx2 or avx512 (default: HDRCAST_KERNEL or auto; the "
                  "decoder uses AVX2 under avx512)");
  return {cmd, [o]() {
            auto isa = o->kernel == "auto" ? default_kernel_isa() : resolve_kernel_isa(o->kernel);
            if (!isa) {
              fmt::print(stderr, "hdrcast decode: --kernel: {}\n", isa.error().message);
              return kExitUsage;
            }
            const std::string ext = std::filesystem::path(o->out).extension().string();
            RgbeDecoder decoder(rgbe_kernels(*isa));
            FloatImage image;
            FloatDecodeOptions options;
            options.convention =
                o->convention == "rgbe" ? RgbeConvention::rgbe : RgbeConvention::radiance;
            options.raw = o->raw;
            auto header = decoder.decode_file(o->file, image, options);
            if (!header) {
              fmt::print(stderr, "hdrcast decode: {}\n", header.error().message);
              return kExitFailure;
            }
            FloatWriteOptions form;
            form.half = o->half;
            form.compression = o->compression;
            Result<void> written = ext == ".hdr" ? write_rgbe_file(o->out, image)
                                                 : write_float_image(o->out, image, form);
            if (!written) {
              fmt::print(stderr, "hdrcast decode: {}\n", written.error().message);
              return kExitFailure;
            }
            fmt::print(stderr, "{}: {} x {} written to {}\n", o->file, image.width, image.height,
                       o->out);
            return kExitOk;
          }};
}

}  // namespace hdrcast
