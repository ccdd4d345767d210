// ZIP's predictor and byte split undone: the scalar steps on small known cases, and the SSE2
// twins bit-exact to them on random bytes of every length up to 300 and a 1080p chunk's.
#include "image_io/zip_reconstruct.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace hdrcast {
namespace {

std::vector<uint8_t> random_bytes(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<uint8_t> b(n);
  for (uint8_t& x : b) x = uint8_t(rng());
  return b;
}

}  // namespace

TEST(ZipReconstruct, TheScalarStepsUndoWhatOpenExrDoes) {
  std::vector<uint8_t> t = {5, 130, 126, 0};
  undo_zip_predictor_scalar(t.data(), t.size());
  EXPECT_EQ(t, (std::vector<uint8_t>{5, 7, 5, 133}));  // 5, 5+2, 7-2, 5-128 (mod 256)
  const std::vector<uint8_t> split = {'a', 'b', 'c', 'd', 'e'};
  std::vector<uint8_t> out(5);
  interleave_zip_halves_scalar(split.data(), split.size(), out.data());
  EXPECT_EQ(out, (std::vector<uint8_t>{'a', 'd', 'b', 'e', 'c'}));
}

TEST(ZipReconstruct, Sse2GivesTheScalarBytesForEveryLength) {
  std::vector<size_t> lengths;
  for (size_t n = 0; n <= 300; ++n) lengths.push_back(n);
  lengths.push_back(1920 * 16 * 6);  // a 1080p half RGB ZIP chunk
  lengths.push_back(1920 * 16 * 6 + 17);
  for (const size_t n : lengths) {
    const std::vector<uint8_t> in = random_bytes(n, uint32_t(n) + 7);
    std::vector<uint8_t> a = in, b = in;
    undo_zip_predictor_scalar(a.data(), n);
    undo_zip_predictor_sse2(b.data(), n);
    ASSERT_EQ(a, b) << "predictor, " << n << " bytes";
    std::vector<uint8_t> oa(n + 1, 0xEE), ob(n + 1, 0xEE);
    interleave_zip_halves_scalar(in.data(), n, oa.data());
    interleave_zip_halves_sse2(in.data(), n, ob.data());
    ASSERT_EQ(oa, ob) << "interleave, " << n << " bytes";
    ASSERT_EQ(ob[n], 0xEE) << "interleave wrote past " << n << " bytes";
  }
}

TEST(ZipReconstruct, TheScalarKernelTakesTheScalarSteps) {
  EXPECT_EQ(zip_reconstruct(KernelIsa::scalar).undo_predictor, &undo_zip_predictor_scalar);
  EXPECT_EQ(zip_reconstruct(KernelIsa::avx2).undo_predictor, &undo_zip_predictor_sse2);
  EXPECT_EQ(zip_reconstruct(KernelIsa::sse2).interleave, &interleave_zip_halves_sse2);
}

}  // namespace hdrcast
