// Tone mapping: kernels against the scalar specification, against the double reference, on
// overflow-prone and hostile input, and its YUV planes against TurboJPEG's own conversion.
#include "tonemap/tone_mapper.h"

#include <gtest/gtest.h>
#include <turbojpeg.h>

#include <cfloat>
#include <cmath>
#include <cstring>
#include <random>

#include "rgbe/decoder.h"
#include "rgbe/encode.h"
#include "support/test_support.h"

namespace hdrcast {
namespace {

std::vector<float> hostile_pixels(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> e(-40, 40), u(0, 1);
  std::vector<float> v(n * 3);
  const float specials[] = {0.0f, -0.0f, -1.0f, NAN, INFINITY, -INFINITY, FLT_MAX, 1e-45f, 1e-38f};
  for (auto& x : v) x = rng() % 11 == 0 ? specials[rng() % 9] : float(u(rng) * std::exp2(e(rng)));
  return v;
}

std::vector<ToneKernelParams> parameter_grid() {
  std::vector<ToneKernelParams> grid;
  for (float exposure : {1e-30f, 0.18f, 1.0f, 37.0f, 1e30f})
    for (float white : {0.0f, 0.5f, 4.0f, 1e30f})
      for (bool mirror : {false, true})
        for (SrgbQuality q : {SrgbQuality::exact, SrgbQuality::fast}) {
          ToneKernelParams p;
          p.exposure = exposure;
          p.white = white;
          p.mirror = mirror;
          p.srgb = q;
          grid.push_back(p);
        }
  return grid;
}

// The default parameters with the fast method.
ToneKernelParams fast_method() {
  ToneKernelParams p;
  p.srgb = SrgbQuality::fast;
  return p;
}

// Row lengths for the kernel comparisons: every short tail, and lengths that run one, two and
// several whole steps (four vectors a step: 64 pixels on AVX-512) with and without a tail.
std::vector<int> row_lengths() {
  std::vector<int> n;
  for (int count = 0; count <= 20; ++count) n.push_back(count);
  for (int count : {27, 34, 41, 48, 55, 62, 63, 64, 65, 127, 128, 129, 200, 263})
    n.push_back(count);
  return n;
}
constexpr int kLongestRow = 263;

class ToneKernelTest : public ::testing::TestWithParam<KernelIsa> {
 protected:
  const ToneKernels& simd() const { return tone_kernels(GetParam()); }
  const ToneKernels& spec() const { return tone_kernels(KernelIsa::scalar); }
  // The scalar twin's parameters for `p`: where the kernel's fast method gives the exact codes
  // (SSE2), the scalar exact method specifies it.
  ToneKernelParams twin(ToneKernelParams p) const {
    if (simd().fast_is_exact && p.srgb == SrgbQuality::fast) p.srgb = SrgbQuality::exact;
    return p;
  }
};

TEST_P(ToneKernelTest, RgbxIsBitIdenticalForEveryParameterTailAndHostileValue) {
  const auto px = hostile_pixels(kLongestRow, 1);
  for (const ToneKernelParams& p : parameter_grid())
    for (int count : row_lengths()) {
      std::vector<uint8_t> a(4 * kLongestRow + 4, 7), b(4 * kLongestRow + 4, 7);
      simd().float_to_rgbx(px.data(), a.data(), count, p);
      spec().float_to_rgbx(px.data(), b.data(), count, twin(p));
      ASSERT_EQ(a, b) << "count " << count << " exposure " << p.exposure << " white " << p.white
                      << " mirror " << p.mirror << " fast " << (p.srgb == SrgbQuality::fast);
    }
}

// The decodes the RGBE tests run: with a scale (the curve keeps its clamps), and without one
// (clean input: the curve leaves them out, ToneMode::clean).
std::vector<RgbeToFloatParams> rgbe_decodes() {
  RgbeToFloatParams scaled;
  scaled.scaled = true;
  scaled.scale[1] = 0.5f;
  scaled.scale[2] = 2.0f;
  return {scaled, RgbeToFloatParams{}};
}

// The float path's input for RGBE pixels: decoded, values below 2^-126 as 0 (as the RGBE tone
// kernels take them).
std::vector<float> decoded_as_tone_kernels_take(const std::vector<uint8_t>& rgbe,
                                                const RgbeToFloatParams& d) {
  const size_t n = rgbe.size() / 4;
  std::vector<float> px(3 * n);
  rgbe_kernels(KernelIsa::scalar).rgbe_to_float(rgbe.data(), px.data(), int(n), d);
  for (size_t i = 0; i < n; ++i)
    if (rgbe[4 * i + 3] < 10) px[3 * i] = px[3 * i + 1] = px[3 * i + 2] = 0.0f;
  return px;
}

// Every byte value at random (E up to 255: channels up to 255.5 * 2^119), black and E < 10
// among them; every kernel equals the scalar twin, and the RGBE path the float path, with and
// without the clamps the clean path leaves out.
TEST_P(ToneKernelTest, RgbePathIsBitIdentical) {
  std::mt19937 rng(2);
  std::vector<uint8_t> rgbe(4 * kLongestRow);
  for (auto& b : rgbe) b = uint8_t(rng());
  for (size_t i = 0; i < kLongestRow; i += 6)
    rgbe[4 * i + 3] = uint8_t(rng() % 12);  // E < 10 and black
  for (size_t i = 3; i < kLongestRow; i += 11) rgbe[4 * i + 3] = 255;
  for (const RgbeToFloatParams& d : rgbe_decodes()) {
    const std::vector<float> px = decoded_as_tone_kernels_take(rgbe, d);
    for (const ToneKernelParams& p : parameter_grid())
      for (int count : {1, 7, 8, 9, 70, 127, 200, 263}) {
        std::vector<uint8_t> a(4 * kLongestRow, 1), b(4 * kLongestRow, 1), c(4 * kLongestRow, 1);
        simd().rgbe_to_rgbx(rgbe.data(), a.data(), count, p, d);
        spec().rgbe_to_rgbx(rgbe.data(), b.data(), count, twin(p), d);
        spec().float_to_rgbx(px.data(), c.data(), count, twin(p));
        ASSERT_EQ(a, b) << "count " << count << " scaled " << d.scaled;
        ASSERT_EQ(b, c) << "count " << count << " scaled " << d.scaled;
      }
  }
}

// Row lengths for the YUV rows: below one step, exactly one, two and three steps of four
// chains (SSE2 16 pixels, AVX2 32, AVX-512 64: the software-pipelined loop's first and last
// group alone, and with the loop between), and remainders.
constexpr int kYuvRowLengths[] = {1,  2,  3,  8,  15,  16,  17,  32,  33,  48, 63,
                                  64, 65, 70, 96, 127, 128, 129, 192, 200, 263};

TEST_P(ToneKernelTest, Yuv420IsBitIdenticalForOddAndEvenWidths) {
  constexpr int w = kLongestRow, cw = (w + 1) / 2;
  const auto px = hostile_pixels(2 * w, 3);
  for (const ToneKernelParams& p :
       {ToneKernelParams{}, fast_method(), parameter_grid()[7], parameter_grid()[30]})
    for (int count : kYuvRowLengths) {
      std::vector<int32_t> scratch(size_t(count) +
                                   1);  // exactly the contract: ASan sees an overrun
      std::vector<uint8_t> ya(2 * w), yb(2 * w), ua(cw), ub(cw), va(cw), vb(cw);
      simd().float_to_yuv420(px.data(), px.data() + 3 * w, ya.data(), ya.data() + w, ua.data(),
                             va.data(), count, p, scratch.data());
      spec().float_to_yuv420(px.data(), px.data() + 3 * w, yb.data(), yb.data() + w, ub.data(),
                             vb.data(), count, twin(p), scratch.data());
      ASSERT_EQ(ya, yb) << count;
      ASSERT_EQ(ua, ub) << count;
      ASSERT_EQ(va, vb) << count;
    }
}

TEST_P(ToneKernelTest, RgbeYuv420IsBitIdenticalAndEqualsTheFloatPath) {
  constexpr int w = kLongestRow, cw = (w + 1) / 2;
  std::mt19937 rng(4);
  std::vector<uint8_t> rgbe(4 * 2 * w);
  for (auto& b : rgbe) b = uint8_t(rng());
  for (size_t i = 0; i < 2 * w; i += 7) rgbe[4 * i + 3] = uint8_t(rng() % 12);  // E < 10 and black
  for (size_t i = 5; i < 2 * w; i += 13) rgbe[4 * i + 3] = 255;
  for (const RgbeToFloatParams& d : rgbe_decodes()) {
    const std::vector<float> px = decoded_as_tone_kernels_take(rgbe, d);
    for (const ToneKernelParams& p :
         {ToneKernelParams{}, fast_method(), parameter_grid()[7], parameter_grid()[30],
          parameter_grid()[0], parameter_grid()[parameter_grid().size() - 1]})
      for (int count : kYuvRowLengths) {
        std::vector<int32_t> scratch(size_t(count) + 1);
        std::vector<uint8_t> ya(2 * w), yb(2 * w), yc(2 * w), ua(cw), ub(cw), uc(cw), va(cw),
            vb(cw), vc(cw);
        simd().rgbe_to_yuv420(rgbe.data(), rgbe.data() + 4 * w, ya.data(), ya.data() + w, ua.data(),
                              va.data(), count, p, d, scratch.data());
        spec().rgbe_to_yuv420(rgbe.data(), rgbe.data() + 4 * w, yb.data(), yb.data() + w, ub.data(),
                              vb.data(), count, twin(p), d, scratch.data());
        spec().float_to_yuv420(px.data(), px.data() + 3 * w, yc.data(), yc.data() + w, uc.data(),
                               vc.data(), count, twin(p), scratch.data());
        ASSERT_EQ(ya, yb) << count;
        ASSERT_EQ(ua, ub) << count;
        ASSERT_EQ(va, vb) << count;
        ASSERT_EQ(yb, yc) << count;
        ASSERT_EQ(ub, uc) << count;
        ASSERT_EQ(vb, vc) << count;
      }
  }
}

INSTANTIATE_TEST_SUITE_P(Isa, ToneKernelTest, ::testing::ValuesIn(supported_kernel_isas()),
                         [](const auto& param_info) {
                           return std::string(to_string(param_info.param));
                         });

struct CodeDiff {
  int max = 0;
  double fraction = 0;
};
CodeDiff diff(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b) {
  CodeDiff d;
  size_t n = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    const int k = std::abs(int(a[i]) - int(b[i]));
    d.max = std::max(d.max, k);
    n += k != 0;
  }
  d.fraction = double(n) / double(a.size());
  return d;
}

TEST(ToneMapper, ExactAndFastMethodsAgainstTheDoubleReference) {
  HDRCAST_KERNELS_OR_SKIP(k);
  const FloatImage img = test::random_float_image(640, 360, 9, -12, 6);
  ToneMapper mapper(tone_kernels(k->isa));
  for (bool mirror : {false, true}) {
    ToneSettings t;
    t.mirror = mirror;
    std::vector<uint8_t> ref, exact, fast;
    ToneKernelParams p = tone_kernel_params(t, 0.05);
    reference_tonemap_rgbx(img, p, ref);
    mapper.to_rgbx(img, p, exact);
    p.srgb = SrgbQuality::fast;
    mapper.to_rgbx(img, p, fast);
    const CodeDiff de = diff(exact, ref), df = diff(fast, ref);
    EXPECT_LE(de.max, 1) << "mirror " << mirror;
    EXPECT_LT(de.fraction, 1e-4) << "mirror " << mirror;  // only float vs double curve ties
    EXPECT_LE(df.max, 1);
    EXPECT_LT(df.fraction, mirror ? 1e-4 : 0.01);
  }
}

TEST(ToneMapper, NoFiniteInputOverflowsAndHostileInputGivesBlackOrWhite) {
  HDRCAST_KERNELS_OR_SKIP(k);
  FloatImage img;
  img.resize(6, 1);
  const float values[6][3] = {
      {FLT_MAX, FLT_MAX, FLT_MAX}, {NAN, NAN, NAN}, {-5, -5, -5}, {INFINITY, 0, 0},
      {1e-38f, 1e-38f, 1e-38f},    {FLT_MAX, 0, 0}};
  for (int i = 0; i < 6; ++i)
    for (int c = 0; c < 3; ++c) img.rgb[size_t(3 * i + c)] = values[i][c];
  ToneMapper mapper(tone_kernels(k->isa));
  for (float exposure : {1e-30f, 1.0f, 1e30f})
    for (float white : {0.0f, 1e-3f, 4.0f}) {
      ToneKernelParams p;
      p.exposure = exposure;
      p.white = white;
      std::vector<uint8_t> out;
      mapper.to_rgbx(img, p, out);
      SCOPED_TRACE(testing::Message() << "exposure " << exposure << " white " << white);
      EXPECT_EQ(out[4], 0);  // NaN: black
      EXPECT_EQ(out[8], 0);  // negative: black
      if (exposure >= 1.0f) {
        EXPECT_EQ(out[0], 255);   // the largest float: white, not NaN
        EXPECT_EQ(out[20], 255);  // a saturated red at the largest float: full red
        EXPECT_EQ(out[21], 0);
      }
    }
}

TEST(ToneMapper, WhitePointMapsToFullWhiteAndHueIsKept) {
  HDRCAST_KERNELS_OR_SKIP(k);
  ToneMapper mapper(tone_kernels(k->isa));
  FloatImage img;
  img.resize(3, 1);
  const float grey_at_white = 4.0f / 0.5f;  // Ls = exposure * L = white
  const float rgb[9] = {grey_at_white,
                        grey_at_white,
                        grey_at_white,
                        0.98f * grey_at_white,
                        0.98f * grey_at_white,
                        0.98f * grey_at_white,
                        0.4f,
                        0.2f,
                        0.1f};
  std::copy(rgb, rgb + 9, img.rgb.begin());
  ToneKernelParams p;
  p.exposure = 0.5f;
  p.white = 4.0f;
  std::vector<uint8_t> out;
  mapper.to_rgbx(img, p, out);
  EXPECT_EQ(out[0], 255);
  EXPECT_LT(out[4], 255);  // just below the white point: not yet white
  EXPECT_GT(out[4], 250);
  // Hue: the coloured pixel's linear channels keep the 4:2:1 ratio (to 8-bit precision).
  auto linear = [](int code) {
    const double v = code / 255.0;
    return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
  };
  EXPECT_NEAR(linear(out[8]) / linear(out[9]), 2.0, 0.06);
  EXPECT_NEAR(linear(out[9]) / linear(out[10]), 2.0, 0.1);
}

TEST(ToneMapper, MirrorModeIsTheSdkPerChannelOperator) {
  HDRCAST_KERNELS_OR_SKIP(k);
  ToneSettings t;
  t.mirror = true;
  t.middle_grey = 0.72;  // HDRFormats' MIDDLE_GRAY
  const double adapted = 0.3;
  const ToneKernelParams p = tone_kernel_params(t, adapted);
  EXPECT_FLOAT_EQ(p.exposure, float(0.72 / (0.3 + 0.001)));
  FloatImage img;
  img.resize(1, 1);
  img.rgb = {0.5f, 2.0f, 0.01f};
  std::vector<uint8_t> out;
  ToneMapper(tone_kernels(k->isa)).to_rgbx(img, p, out);
  for (int c = 0; c < 3; ++c) {
    const double x = double(img.rgb[size_t(c)]) * 0.72 / 0.301;
    EXPECT_EQ(out[size_t(c)], int(std::floor(x / (1 + x) * 255 + 0.5))) << c;
  }
}

TEST(ToneMapper, RgbePathEqualsDecodingThenMapping) {
  HDRCAST_KERNELS_OR_SKIP(k);
  RgbeImage rgbe;
  encode_rgbe_image(test::random_float_image(123, 17, 5, -20, 20), rgbe);
  const RgbeToFloatParams d = rgbe_float_params(RgbeHeader{}, {});
  FloatImage decoded;
  rgbe_image_to_float(rgbe, d, *k, decoded);
  ToneMapper mapper(tone_kernels(k->isa));
  const ToneKernelParams p = tone_kernel_params(ToneSettings{}, 0.5);
  std::vector<uint8_t> a, b;
  mapper.to_rgbx(rgbe, d, p, a);
  mapper.to_rgbx(decoded, p, b);
  EXPECT_EQ(a, b);
}

TEST(ToneMapper, Yuv420PlanesEqualTurboJpegsOwnConversionOfOurRgb) {
  HDRCAST_KERNELS_OR_SKIP(k);
  tjhandle tj = tjInitCompress();
  ASSERT_NE(tj, nullptr);
  for (auto [w, h] : {std::pair{64, 32}, std::pair{37, 21}, std::pair{1, 1}, std::pair{2, 3}}) {
    const FloatImage img = test::random_float_image(w, h, uint32_t(w * h), -8, 4);
    ToneMapper mapper(tone_kernels(k->isa));
    const ToneKernelParams p = tone_kernel_params(ToneSettings{}, 0.2);
    std::vector<uint8_t> rgbx;
    mapper.to_rgbx(img, p, rgbx);
    Yuv420Image ours;
    mapper.to_yuv420(img, p, ours);
    const int yw = tjPlaneWidth(0, w, TJSAMP_420), yh = tjPlaneHeight(0, h, TJSAMP_420);
    const int cw = tjPlaneWidth(1, w, TJSAMP_420), ch = tjPlaneHeight(1, h, TJSAMP_420);
    std::vector<uint8_t> py(size_t(yw * yh)), pu(size_t(cw * ch)), pv(size_t(cw * ch));
    unsigned char* planes[3] = {py.data(), pu.data(), pv.data()};
    int strides[3] = {yw, cw, cw};
    ASSERT_EQ(0, tjEncodeYUVPlanes(tj, rgbx.data(), w, 4 * w, h, TJPF_RGBX, planes, strides,
                                   TJSAMP_420, 0))
        << tjGetErrorStr2(tj);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        ASSERT_EQ(ours.y[size_t(y * w + x)], py[size_t(y * yw + x)])
            << w << "x" << h << " Y at " << x << "," << y;
    for (int y = 0; y < ours.chroma_height(); ++y)
      for (int x = 0; x < ours.chroma_width(); ++x) {
        ASSERT_EQ(ours.u[size_t(y * ours.chroma_width() + x)], pu[size_t(y * cw + x)])
            << "U at " << x << "," << y;
        ASSERT_EQ(ours.v[size_t(y * ours.chroma_width() + x)], pv[size_t(y * cw + x)])
            << "V at " << x << "," << y;
      }
    EXPECT_EQ(mean_luma(ours), mean_luma_rgbx(rgbx.data(), w, h));
  }
  tjDestroy(tj);
}

}  // namespace
}  // namespace hdrcast

namespace hdrcast {
namespace {

TEST(SrgbExact, EqualsTheDoubleCurveAtEveryThresholdAndOnASweep) {
  auto by_double = [](float c) {
    const double x = std::clamp(double(c), 0.0, 1.0);
    const double v = x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1 / 2.4) - 0.055;
    return int(std::floor(v * 255 + 0.5));
  };
  for (float c = 0; c <= 1.0f; c = std::nextafter(c, 2.0f) + c * 1e-5f)
    ASSERT_EQ(srgb8_exact(c), by_double(c)) << c;
  EXPECT_EQ(srgb8_exact(-1.0f), 0);
  EXPECT_EQ(srgb8_exact(NAN), 0);
  EXPECT_EQ(srgb8_exact(2.0f), 255);
}

// The first float (as bits) whose correctly rounded code is k, k = 1 .. 255, by bisection.
std::vector<uint32_t> first_bits_of_each_code() {
  std::vector<uint32_t> first(256, 0);
  for (int k = 1; k <= 255; ++k) {
    uint32_t lo = 0, hi = 0x3f800000u;
    while (lo < hi) {
      const uint32_t mid = lo + (hi - lo) / 2;
      float c;
      std::memcpy(&c, &mid, 4);
      if (srgb8_exact(c) >= k)
        hi = mid;
      else
        lo = mid + 1;
    }
    first[size_t(k)] = lo;
  }
  return first;
}

// Grey pixels whose mapped value (exposure 1, no white point: c = x / (1 + x)) lands within a
// few ulps of every code's threshold, so nearly every group of the exact path falls inside the
// guard and takes the table, in the chained loops too, which pick the table for each vector of
// a step alone: the RGBX and YUV outputs must still equal the specification's bit for bit.
TEST_P(ToneKernelTest, ValuesAtEveryCodeBoundaryTakeTheTableAndMatchTheSpecification) {
  const std::vector<uint32_t> first = first_bits_of_each_code();
  std::vector<float> px;
  for (int k = 1; k <= 255; ++k) {
    float t;
    std::memcpy(&t, &first[size_t(k)], 4);
    const float x = float(double(t) / (1.0 - double(t)));  // x / (1 + x) = t
    for (int j = -4; j <= 4; ++j) {  // x and the four floats either side of it
      float g = x;
      for (int step = 0; step < std::abs(j); ++step) g = std::nextafter(g, j < 0 ? 0.0f : INFINITY);
      for (int c = 0; c < 3; ++c) px.push_back(g);
    }
  }
  const int count = int(px.size() / 3);
  ToneKernelParams p;
  p.exposure = 1.0f;
  p.white = 0.0f;
  p.srgb = SrgbQuality::exact;
  std::vector<uint8_t> a(4 * size_t(count)), b(4 * size_t(count));
  simd().float_to_rgbx(px.data(), a.data(), count, p);
  spec().float_to_rgbx(px.data(), b.data(), count, p);
  ASSERT_EQ(a, b);
  // And each code is the correctly rounded one of the value the curve gives (the curve's
  // float steps for a grey pixel, as tone_kernel.h takes them), which straddles every threshold.
  std::vector<bool> seen(256);
  for (int i = 0; i < count; ++i) {
    const float x = px[3 * size_t(i)];
    const float l = (p.weights[0] * x + p.weights[1] * x) + p.weights[2] * x;
    const float c = std::min(x * (p.exposure / (1.0f + l * p.exposure)), 1.0f);
    ASSERT_EQ(int(a[4 * size_t(i)]), srgb8_exact(c)) << "pixel " << i << " c " << c;
    seen[a[4 * size_t(i)]] = true;
  }
  for (int k = 1; k <= 255; ++k) ASSERT_TRUE(seen[size_t(k)]) << k;
  // The same pixels as two rows of YUV 4:2:0.
  const int half = count / 2;
  std::vector<int32_t> scratch(size_t(half) + 1);
  std::vector<uint8_t> ya(2 * size_t(half)), yb(ya.size()), ua(size_t(half + 1) / 2), ub(ua.size()),
      va(ua.size()), vb(ua.size());
  simd().float_to_yuv420(px.data(), px.data() + 3 * size_t(half), ya.data(), ya.data() + half,
                         ua.data(), va.data(), half, p, scratch.data());
  spec().float_to_yuv420(px.data(), px.data() + 3 * size_t(half), yb.data(), yb.data() + half,
                         ub.data(), vb.data(), half, p, scratch.data());
  ASSERT_EQ(ya, yb);
  ASSERT_EQ(ua, ub);
  ASSERT_EQ(va, vb);
}

// The exact kernels' table, read as tonemap/kernels.h documents it, against srgb8_exact: on
// every 61st float of [0, 1] and on the 7 floats either side of every code threshold.
TEST(SrgbExact, TableGivesTheExactCodeForEveryFloatTried) {
  const uint32_t* lut = srgb8_lut();
  auto by_table = [&](float c) {
    uint32_t bits;
    std::memcpy(&bits, &c, 4);
    bits = std::max(bits, kSrgbLutFirstBits);  // c >= 0 here
    const uint32_t e = lut[(bits - kSrgbLutFirstBits) >> 15];
    return int(e >> 16) - ((bits & 0x7fff) < (e & 0xffff) ? 1 : 0);
  };
  size_t tried = 0;
  for (uint32_t bits = 0; bits <= 0x3f800000u; bits += 61, ++tried) {
    float c;
    std::memcpy(&c, &bits, 4);
    ASSERT_EQ(by_table(c), srgb8_exact(c)) << c;
  }
  const std::vector<uint32_t> first = first_bits_of_each_code();
  for (int k = 1; k <= 255; ++k) {
    const uint32_t lo = first[size_t(k)];
    for (uint32_t b = lo - 7; b <= std::min(lo + 7, 0x3f800000u); ++b, ++tried) {
      float c;
      std::memcpy(&c, &b, 4);
      ASSERT_EQ(by_table(c), srgb8_exact(c)) << "near the threshold of code " << k;
    }
  }
  EXPECT_GT(tried, 17'000'000u);
}

// The exact encode (series, guard, table) of every kernel the CPU runs gives the correctly
// rounded code for every float in [2^-14, 1], all 117 million of them, and on a sweep below
// (where every code is 0 and the linear segment is far from a boundary). This is the proof
// kSrgbTieGuard rests on. The fast encode is checked on the same floats to be at most 1 off.
TEST(SrgbExact, EncodeOfEveryKernelIsExactForEveryFloatInTheCurve) {
  const std::vector<uint32_t> first = first_bits_of_each_code();
  const auto isas = supported_kernel_isas();
  constexpr uint32_t kChunk = 1u << 20;
  const uint32_t lo = 0x38800000u /* 2^-14 */, hi = 0x3f800000u /* 1 */;
  std::vector<float> c(kChunk);
  std::vector<uint8_t> want(kChunk), got(kChunk);
  int code = 0;
  uint64_t tried = 0;
  for (uint32_t start = lo; start <= hi; start += kChunk) {
    const uint32_t n = std::min(kChunk, hi - start + 1);
    for (uint32_t i = 0; i < n; ++i) {
      const uint32_t b = start + i;
      std::memcpy(&c[i], &b, 4);
      while (code < 255 && b >= first[size_t(code + 1)]) ++code;
      want[i] = uint8_t(code);
    }
    for (KernelIsa isa : isas) {
      tone_kernels(isa).encode_srgb8(c.data(), got.data(), int(n), SrgbQuality::exact);
      if (std::memcmp(got.data(), want.data(), n) != 0) {
        for (uint32_t i = 0; i < n; ++i)
          ASSERT_EQ(int(got[i]), int(want[i]))
              << to_string(isa) << " at " << c[i] << " (bits " << start + i << ")";
      }
      tone_kernels(isa).encode_srgb8(c.data(), got.data(), int(n), SrgbQuality::fast);
      for (uint32_t i = 0; i < n; i += 97)
        ASSERT_LE(std::abs(int(got[i]) - int(want[i])), 1) << c[i];
    }
    tried += n;
  }
  EXPECT_EQ(tried, uint64_t(hi - lo) + 1);
  // Below 2^-14: every 4099th float, and the values the clamp sees.
  std::vector<float> below;
  for (uint32_t b = 0; b < lo; b += 4099) {
    float f;
    std::memcpy(&f, &b, 4);
    below.push_back(f);
  }
  for (float f : {-1.0f, -0.0f, NAN, INFINITY, 2.0f, 1.0f}) below.push_back(f);
  for (KernelIsa isa : isas) {
    std::vector<uint8_t> out(below.size());
    tone_kernels(isa).encode_srgb8(below.data(), out.data(), int(below.size()), SrgbQuality::exact);
    for (size_t i = 0; i < below.size(); ++i)
      ASSERT_EQ(int(out[i]), srgb8_exact(below[i])) << below[i];
  }
}

}  // namespace
}  // namespace hdrcast
