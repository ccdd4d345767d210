// Micro-benchmarks of the RGBE kernels, each run for every instruction set the CPU supports.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "rgbe/kernels.h"

namespace hdrcast {
namespace {

std::vector<uint8_t> random_pixels(size_t n, bool tiny_exponents) {
  std::mt19937 rng(7);
  std::vector<uint8_t> v(n * 4);
  for (size_t i = 0; i < n; ++i) {
    for (int c = 0; c < 3; ++c) v[4 * i + c] = uint8_t(rng());
    v[4 * i + 3] = uint8_t(tiny_exponents ? rng() % 11 : 100 + rng() % 60);
  }
  return v;
}

// rows x 1920 pixels to float: 1 row stays in L1, 1080 rows is a whole 1080p frame.
void BM_rgbe_to_float(benchmark::State& state, KernelIsa isa) {
  const int width = 1920, rows = int(state.range(0));
  const auto src = random_pixels(size_t(width), false);
  std::vector<float> dst(size_t(width) * 3 * size_t(rows));
  const RgbeKernels& k = rgbe_kernels(isa);
  RgbeToFloatParams p;
  for (auto _ : state) {
    for (int r = 0; r < rows; ++r)
      k.rgbe_to_float(src.data(), dst.data() + size_t(r) * width * 3, width, p);
    benchmark::DoNotOptimize(dst.data());
  }
  state.SetItemsProcessed(state.iterations() * width * rows);
}

void BM_interleave_planes(benchmark::State& state, KernelIsa isa) {
  const int width = 1920;
  const auto src = random_pixels(size_t(width), false);
  std::vector<uint8_t> dst(size_t(width) * 4);
  const RgbeKernels& k = rgbe_kernels(isa);
  for (auto _ : state) {
    k.interleave_planes(src.data(), src.data() + width, src.data() + 2 * width,
                        src.data() + 3 * width, dst.data(), width);
    benchmark::DoNotOptimize(dst.data());
  }
  state.SetItemsProcessed(state.iterations() * width);
}

// Channels of 1920 bytes coded as runs and literals of the given mean length, kind and length
// at random: 1024 different ones in turn (up to 2 MB, read in order), so that the branch
// predictor cannot learn the codes by heart (with 64 it did: the branching loop then ran mean
// length 4 in 0.7 us a channel, against 2.4 with 1024). `branch_free` picks the kernel's second
// loop.
void BM_expand_rle_channel(benchmark::State& state, KernelIsa isa, bool branch_free) {
  const int width = 1920, mean = int(state.range(0)), channels = 1024;
  std::mt19937 rng(3);
  std::vector<uint8_t> coded;
  std::vector<size_t> starts;
  for (int c = 0; c < channels; ++c) {
    starts.push_back(coded.size());
    for (int x = 0; x < width;) {
      const int n = std::min(width - x, 1 + int(rng() % unsigned(2 * mean)));
      const bool run = (rng() & 1) && n <= 127;
      if (run) {
        coded.push_back(uint8_t(128 + n));
        coded.push_back(uint8_t(rng()));
      } else {
        const int lit = std::min(n, 128);
        coded.push_back(uint8_t(lit));
        for (int i = 0; i < lit; ++i) coded.push_back(uint8_t(rng()));
        x += lit;
        continue;
      }
      x += n;
    }
  }
  coded.resize(coded.size() + 256);  // input slack like a real file's following scanlines
  std::vector<uint8_t> dst(size_t(width) + kRleStoreSlack);
  const RgbeKernels& k = rgbe_kernels(isa);
  const auto expand = branch_free ? k.expand_rle_channel_branch_free : k.expand_rle_channel;
  RleFault fault;
  int c = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(expand(coded.data() + starts[size_t(c)], coded.data() + coded.size(),
                                    dst.data(), width, &fault));
    c = (c + 1) % channels;
  }
  state.SetItemsProcessed(state.iterations() * width);
}

void register_all() {
  for (KernelIsa isa : supported_kernel_isas()) {
    const std::string n(to_string(isa));
    benchmark::RegisterBenchmark(("rgbe_to_float/" + n).c_str(), BM_rgbe_to_float, isa)
        ->Arg(1)
        ->Arg(1080);
    benchmark::RegisterBenchmark(("interleave_planes/" + n).c_str(), BM_interleave_planes, isa);
    for (const bool branch_free : {false, true})
      benchmark::RegisterBenchmark(
          ((branch_free ? "expand_rle_channel_branch_free/" : "expand_rle_channel/") + n).c_str(),
          BM_expand_rle_channel, isa, branch_free)
          ->Arg(4)
          ->Arg(16)
          ->Arg(64);
  }
}

const int registered = (register_all(), 0);

}  // namespace
}  // namespace hdrcast
