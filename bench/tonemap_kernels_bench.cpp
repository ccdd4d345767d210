// Micro-benchmarks of the key and tone-mapping kernels on L1-resident 1920-pixel rows, per ISA.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "key/kernels.h"
#include "tonemap/kernels.h"

namespace hdrcast {
namespace {

std::vector<float> row_pixels(int n) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(0.0f, 3.0f);
  std::vector<float> v(size_t(n) * 3);
  for (auto& x : v) x = u(rng);
  return v;
}

// The tone map's parameters for `mode`: 0 exact, 1 fast, 2 mirror.
ToneKernelParams row_params(int mode) {
  ToneKernelParams p;
  p.exposure = 0.5f;
  p.srgb = mode == 1 ? SrgbQuality::fast : SrgbQuality::exact;
  p.mirror = mode == 2;
  return p;
}

void BM_tonemap_row(benchmark::State& state, KernelIsa isa, int mode) {
  const int n = 1920;
  const auto px = row_pixels(n);
  std::vector<uint8_t> out(size_t(n) * 4);
  const ToneKernelParams p = row_params(mode);
  const ToneKernels& k = tone_kernels(isa);
  for (auto _ : state) {
    k.float_to_rgbx(px.data(), out.data(), n, p);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * n);
}

// Two such rows to Y, U and V planes (the fused path TurboJPEG's planar compressor takes).
void BM_tonemap_yuv_rows(benchmark::State& state, KernelIsa isa, int mode) {
  const int n = 1920;
  const auto px = row_pixels(2 * n);
  std::vector<uint8_t> y(2 * size_t(n)), u(size_t(n) / 2), v(size_t(n) / 2);
  std::vector<int32_t> scratch(size_t(n) + 1);
  const ToneKernelParams p = row_params(mode);
  const ToneKernels& k = tone_kernels(isa);
  for (auto _ : state) {
    k.float_to_yuv420(px.data(), px.data() + 3 * size_t(n), y.data(), y.data() + n, u.data(),
                      v.data(), n, p, scratch.data());
    benchmark::DoNotOptimize(y.data());
    benchmark::DoNotOptimize(u.data());
  }
  state.SetItemsProcessed(state.iterations() * 2 * n);
}

// The pipeline's path: two rows of RGBE pixels (mantissas at random, exponents around 1) with
// the white point at its default, as ToneMapper maps a decoded frame.
void BM_tonemap_yuv_rgbe_rows(benchmark::State& state, KernelIsa isa, int mode) {
  const int n = 1920;
  std::mt19937 rng(1);
  std::vector<uint8_t> px(8 * size_t(n));
  for (size_t i = 0; i < px.size(); ++i) px[i] = uint8_t(i % 4 == 3 ? 124 + rng() % 8 : rng());
  std::vector<uint8_t> y(2 * size_t(n)), u(size_t(n) / 2), v(size_t(n) / 2);
  std::vector<int32_t> scratch(size_t(n) + 1);
  ToneKernelParams p = row_params(mode);
  p.white = ToneKernelParams{}.white;
  const RgbeToFloatParams d;
  const ToneKernels& k = tone_kernels(isa);
  for (auto _ : state) {
    k.rgbe_to_yuv420(px.data(), px.data() + 4 * size_t(n), y.data(), y.data() + n, u.data(),
                     v.data(), n, p, d, scratch.data());
    benchmark::DoNotOptimize(y.data());
    benchmark::DoNotOptimize(u.data());
  }
  state.SetItemsProcessed(state.iterations() * 2 * n);
}

void BM_key_row(benchmark::State& state, KernelIsa isa, bool fast) {
  const int n = 1920;
  const auto px = row_pixels(n);
  KeyLumParams p;
  p.fast = fast;
  const KeyKernels& k = key_kernels(isa);
  for (auto _ : state) benchmark::DoNotOptimize(k.sum_log2_float(px.data(), n, 1, p));
  state.SetItemsProcessed(state.iterations() * n);
}

// The key straight from one row of RGBE bytes (what the pipeline meters direct-view frames with).
void BM_key_rgbe_row(benchmark::State& state, KernelIsa isa) {
  const int n = 1920;
  std::mt19937 rng(1);
  std::vector<uint8_t> px(4 * size_t(n));
  for (size_t i = 0; i < px.size(); ++i) px[i] = uint8_t(i % 4 == 3 ? 120 + rng() % 16 : rng());
  const KeyRgbeParams p;
  const KeyKernels& k = key_kernels(isa);
  for (auto _ : state) benchmark::DoNotOptimize(k.sum_log2_rgbe(px.data(), n, 1, p));
  state.SetItemsProcessed(state.iterations() * n);
}

void register_all() {
  for (KernelIsa isa : supported_kernel_isas()) {
    const std::string n(to_string(isa));
    for (int mode : {0, 1, 2}) {
      const char* m = mode == 0 ? "exact" : mode == 1 ? "fast" : "mirror";
      benchmark::RegisterBenchmark(("tonemap_row/" + std::string(m) + "/" + n).c_str(),
                                   BM_tonemap_row, isa, mode);
      benchmark::RegisterBenchmark(("tonemap_yuv_rows/" + std::string(m) + "/" + n).c_str(),
                                   BM_tonemap_yuv_rows, isa, mode);
      benchmark::RegisterBenchmark(("tonemap_yuv_rgbe_rows/" + std::string(m) + "/" + n).c_str(),
                                   BM_tonemap_yuv_rgbe_rows, isa, mode);
    }
    for (bool fast : {false, true})
      benchmark::RegisterBenchmark(
          ("key_row/" + std::string(fast ? "fast/" : "exact/") + n).c_str(), BM_key_row, isa, fast);
    benchmark::RegisterBenchmark(("key_rgbe_row/" + n).c_str(), BM_key_rgbe_row, isa);
  }
}

const int registered = (register_all(), 0);

}  // namespace
}  // namespace hdrcast
