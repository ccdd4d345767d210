// Whole-frame decode of a procedural 1080p sky per instruction set, to RGBE bytes and to float.
#include <benchmark/benchmark.h>

#include "generate/procedural_sky.h"
#include "rgbe/decoder.h"
#include "rgbe/writer.h"

namespace hdrcast {
namespace {

const std::vector<uint8_t>& sky_file(bool flat) {
  static const auto make = [](bool f) {
    FloatImage sky;
    render_sky(SkyParams{}, 1920, 1080, sky);
    RgbeWriteOptions o;
    o.force_flat = f;
    std::vector<uint8_t> bytes;
    write_rgbe(sky, o, bytes);
    return bytes;
  };
  static const std::vector<uint8_t> rle = make(false), flat_bytes = make(true);
  return flat ? flat_bytes : rle;
}

void BM_decode(benchmark::State& state, KernelIsa isa, bool flat, bool to_float) {
  const auto& bytes = sky_file(flat);
  RgbeDecoder decoder(rgbe_kernels(isa));
  RgbeImage rgbe;
  FloatImage f;
  for (auto _ : state) {
    if (to_float) {
      benchmark::DoNotOptimize(decoder.decode(bytes, "sky", f).ok());
    } else {
      benchmark::DoNotOptimize(decoder.decode(bytes, "sky", rgbe).ok());
    }
  }
  state.SetItemsProcessed(state.iterations() * 1920 * 1080);
}

void register_all() {
  for (KernelIsa isa : supported_kernel_isas())
    for (bool flat : {false, true})
      for (bool to_float : {false, true}) {
        const std::string name = std::string("decode_1080p/") + (flat ? "flat/" : "rle/") +
                                 (to_float ? "float/" : "rgbe/") + std::string(to_string(isa));
        benchmark::RegisterBenchmark(name.c_str(), BM_decode, isa, flat, to_float)
            ->Unit(benchmark::kMillisecond);
      }
}

const int registered = (register_all(), 0);

}  // namespace
}  // namespace hdrcast
