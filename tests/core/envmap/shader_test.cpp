// The environment-mapping shader: analytic colours, symmetry, the reflection behind the
// camera, SIMD lanes against the scalar shader, the double reference, the torus and a golden
// 64x64 frame.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <numbers>

#include "envmap/renderer.h"
#include "generate/procedural_sky.h"
#include "support/envmap_support.h"
#include "support/test_support.h"
#include "tonemap/tone_mapper.h"

namespace hdrcast {
namespace {

// The ray through pixel (x, y), in double.
void ray(const ShadeParams& p, int x, int y, double d[3]) {
  const double nx = (x + 0.5) * 2 / p.width - 1, ny = 1 - (y + 0.5) * 2 / p.height;
  for (int k = 0; k < 3; ++k) d[k] = p.forward[k] + p.right[k] * nx + p.up[k] * ny;
  const double l = std::hypot(d[0], d[1], d[2]);
  for (int k = 0; k < 3; ++k) d[k] /= l;
}

EnvmapSettings small_view(int w, int h, EnvmapMode mode) {
  EnvmapSettings s;
  s.width = w;
  s.height = h;
  s.mode = mode;
  s.camera.distance = 3;
  s.camera.elevation_deg = 20;
  s.camera.start_deg = 30;
  s.camera.fov_deg = 60;
  return s;
}

CubeMap cube_of(const RgbeImage& env, int face,
                const RgbeKernels& kernels = rgbe_kernels(KernelIsa::scalar)) {
  CubeMapBuilder builder(kernels);
  CubeMap cube;
  builder.build(env, face, RgbeToFloatParams{}, true, cube);
  return cube;
}

class ShaderTest : public ::testing::TestWithParam<KernelIsa> {
 protected:
  const EnvmapKernels& kernels() const { return envmap_kernels(GetParam()); }
};

TEST_P(ShaderTest, UniformEnvironmentGivesTheAnalyticColour) {
  const uint8_t texel[4] = {200, 100, 50, 130};
  const CubeMap cube = cube_of(test::uniform_environment(64, 32, texel), 8);
  for (EnvmapMode mode : {EnvmapMode::mirror, EnvmapMode::exact}) {
    const EnvmapSettings s = small_view(33, 31, mode);
    const ShadeParams p = shade_params(s, 0.0);
    FloatImage img;
    EnvmapRenderer(s, kernels()).render(cube, 0.0, img);
    // Mirror decodes m / 255 * 2^(E - 128); exact (m + 0.5) / 256 * 2^(E - 128).
    double env[3];
    for (int c = 0; c < 3; ++c)
      env[c] = (mode == EnvmapMode::mirror ? texel[c] / 255.0 : (texel[c] + 0.5) / 256) * 4;
    int object = 0, back = 0;
    for (int y = 0; y < s.height; ++y)
      for (int x = 0; x < s.width; ++x) {
        double d[3];
        ray(p, x, y, d);
        const double b = p.eye[0] * d[0] + p.eye[1] * d[1] + p.eye[2] * d[2];
        const double disc = b * b - (9 - 1);
        const float* px = img.row(y) + 3 * size_t(x);
        if (disc < -1e-3) {  // clearly the background
          ++back;
          for (int c = 0; c < 3; ++c) ASSERT_NEAR(px[c], env[c], 2e-6 * env[c]) << x << "," << y;
        } else if (disc > 1e-3) {  // clearly the sphere: lerp(saturate(model * N.y), env, 0.2)
          ++object;
          const double t = -b - std::sqrt(disc);
          const double ny = p.eye[1] + t * d[1];
          const double want[3] = {0.2 * env[0], 0.2 * env[1],
                                  0.8 * std::clamp(0.4 * ny, 0.0, 1.0) + 0.2 * env[2]};
          for (int c = 0; c < 3; ++c)
            ASSERT_NEAR(px[c], want[c], 1e-5) << x << "," << y << " channel " << c;
        }
      }
    EXPECT_GT(object, 100);
    EXPECT_GT(back, 100);
  }
}

TEST_P(ShaderTest, MirrorDecodeIsExactForEveryExponent) {
  for (int e = 3; e <= 255; e += 4) {
    const uint8_t texel[4] = {255, 128, 1, uint8_t(e)};
    const CubeMap cube = cube_of(test::uniform_environment(16, 8, texel), 4);
    EnvmapSettings s = small_view(8, 8, EnvmapMode::mirror);
    s.camera.distance = 1000;  // the object is far smaller than a pixel: background only
    FloatImage img;
    EnvmapRenderer(s, kernels()).render(cube, 0.0, img);
    for (int c = 0; c < 3; ++c) {
      const float want = std::ldexp(float(texel[c]) / 255.0f, e - 128);
      EXPECT_FLOAT_EQ(img.row(0)[c], want) << "E " << e << " channel " << c;
    }
  }
}

TEST_P(ShaderTest, CameraOnASymmetryPlaneGivesAMirrorSymmetricImage) {
  // Symmetric about z = 0; a camera at azimuth 0 sits in that plane.
  const RgbeImage env = test::environment_of(256, 128, [](const double d[3], double rgb[3]) {
    rgb[0] = std::exp2(3 * d[1]);
    rgb[1] = std::exp2(2 * d[0]);
    rgb[2] = 1 + d[1] * d[1] + 0.5 * d[0];
  });
  const CubeMap cube = cube_of(env, 32);
  for (EnvmapMode mode : {EnvmapMode::mirror, EnvmapMode::exact}) {
    EnvmapSettings s = small_view(64, 48, mode);
    s.camera.start_deg = 0;
    s.camera.elevation_deg = 25;
    FloatImage img;
    EnvmapRenderer(s, kernels()).render(cube, 0.0, img);
    size_t same = 0, total = 0;
    for (int y = 0; y < 48; ++y)
      for (int x = 0; x < 32; ++x)
        for (int c = 0; c < 3; ++c, ++total) {
          const double a = img.row(y)[3 * x + c], b = img.row(y)[3 * (63 - x) + c];
          same += a == b;
          // Texels whose centres fall exactly on a source pixel edge (the diagonals of the
          // +-Y faces, at multiples of 45 degrees) may round to the pixel on either side; the
          // neighbouring pixels of this environment differ by a few percent.
          ASSERT_NEAR(a, b, 0.08 * std::max(a, b)) << to_string(mode) << " " << x << "," << y;
        }
    EXPECT_GE(double(same) / double(total), mode == EnvmapMode::mirror ? 0.99 : 0.9);
  }
}

TEST_P(ShaderTest, CentreOfTheSphereReflectsWhatIsBehindTheCamera) {
  const RgbeImage env = test::environment_of(512, 256, test::direction_colour);
  const CubeMap cube = cube_of(env, 64);
  for (EnvmapMode mode : {EnvmapMode::mirror, EnvmapMode::exact}) {
    EnvmapSettings s = small_view(65, 65, mode);
    s.object.reflectivity = 1.0;  // the environment alone
    const ShadeParams p = shade_params(s, 0.0);
    FloatImage img;
    EnvmapRenderer(s, kernels()).render(cube, 0.0, img);
    const float* centre = img.row(32) + 3 * 32;
    double behind[3], want[3];
    for (int k = 0; k < 3; ++k)
      behind[k] = p.eye[k] / s.camera.distance;  // from the object to the camera
    test::direction_colour(behind, want);
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(centre[c], want[c], 0.03 * want[c]) << to_string(mode) << " " << c;
    if (mode == EnvmapMode::mirror) {  // exactly the texel that direction selects
      int face;
      double u, v;
      cube_face_coords(behind, face, u, v);
      uint8_t t[4];
      std::memcpy(t, &cube.rgbe[cube.index(face, int(u * 64), int(v * 64))], 4);
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(centre[c], t[c] / 255.0 * std::exp2(t[3] - 128), 1e-6 * want[c]);
    }
  }
}

TEST_P(ShaderTest, SimdLanesEqualTheScalarShader) {
  const RgbeImage env = test::random_rgbe_image(256, 128, 7);
  const CubeMap cube = cube_of(env, 32);
  for (ShapeKind shape : {ShapeKind::sphere, ShapeKind::torus})
    for (EnvmapMode mode : {EnvmapMode::mirror, EnvmapMode::exact})
      for (double t : {0.0, 1.3, 7.9}) {
        EnvmapSettings s = small_view(67, 37, mode);  // 67: a tail on every lane width
        s.object.shape = shape;
        s.camera.degrees_per_second = 33;
        FloatImage a, b;
        EnvmapRenderer(s, kernels()).render(cube, t, a);
        EnvmapRenderer(s, envmap_kernels(KernelIsa::scalar)).render(cube, t, b);
        ASSERT_EQ(0, std::memcmp(a.rgb.data(), b.rgb.data(), a.rgb.size() * sizeof(float)))
            << to_string(shape) << " " << to_string(mode) << " t " << t;
      }
}

// Eight-bit output of a frame: tone mapped as the pipeline does (mirror: the SDK's operator).
std::vector<uint8_t> tone_mapped(const FloatImage& img, EnvmapMode mode) {
  ToneSettings tone;
  tone.mirror = mode == EnvmapMode::mirror;
  ToneMapper mapper(tone_kernels(KernelIsa::scalar));
  std::vector<uint8_t> out;
  mapper.to_rgbx(img, tone_kernel_params(tone, 0.5), out);
  return out;
}

std::vector<uint8_t> reference_mapped(const std::vector<double>& rgb, int w, int h,
                                      EnvmapMode mode) {
  FloatImage img;
  img.resize(w, h);
  for (size_t i = 0; i < rgb.size(); ++i) img.rgb[i] = float(rgb[i]);
  ToneSettings tone;
  tone.mirror = mode == EnvmapMode::mirror;
  std::vector<uint8_t> out;
  reference_tonemap_rgbx(img, tone_kernel_params(tone, 0.5), out);
  return out;
}

TEST(ShaderReference, FloatShaderIsWithinALevelOfTheDoubleReferenceAlmostEverywhere) {
  FloatImage sky;
  render_sky(SkyParams{}, 512, 256, sky);
  RgbeImage env;
  encode_rgbe_image(sky, env);
  const CubeMap cube = cube_of(env, 64);
  for (EnvmapMode mode : {EnvmapMode::mirror, EnvmapMode::exact}) {
    const EnvmapSettings s = small_view(160, 90, mode);
    FloatImage img;
    EnvmapRenderer(s, envmap_kernels(KernelIsa::scalar)).render(cube, 0.5, img);
    std::vector<double> ref;
    render_envmap_reference(s, cube, 0.5, ref);
    const auto a = tone_mapped(img, mode), b = reference_mapped(ref, s.width, s.height, mode);
    size_t over = 0;
    for (size_t i = 0; i < a.size(); ++i) over += std::abs(int(a[i]) - int(b[i])) > 1;
    // A float ray may land in the texel next to the double one's at a texel boundary.
    EXPECT_LE(double(over) / double(a.size()), 0.002) << to_string(mode);
  }
}

TEST_P(ShaderTest, TorusShowsTheBackgroundThroughItsHole) {
  const uint8_t texel[4] = {200, 100, 50, 129};
  const CubeMap cube = cube_of(test::uniform_environment(32, 16, texel), 8);
  EnvmapSettings s = small_view(41, 41, EnvmapMode::mirror);
  s.object.shape = ShapeKind::torus;
  s.object.radius = 1.0;
  s.object.minor_radius = 0.3;
  s.camera.elevation_deg = 89;  // looking down the axis
  s.camera.distance = 4;
  FloatImage img;
  EnvmapRenderer(s, kernels()).render(cube, 0.0, img);
  const float env_r = 200 / 255.0f * 2;
  EXPECT_FLOAT_EQ(img.row(20)[3 * 20], env_r) << "the hole";
  // The ring, half-way between hole and rim, reflects 0.2 of the environment's red.
  const ShadeParams p = shade_params(s, 0.0);
  int ring = 0;
  for (int x = 0; x < 41; ++x) {
    double d[3];
    ray(p, x, 20, d);
    const double t = -p.eye[1] / d[1];  // where the ray crosses y = 0
    const double r = std::hypot(p.eye[0] + t * d[0], p.eye[2] + t * d[2]);
    if (std::fabs(r - 1.0) < 0.15) {
      ++ring;
      EXPECT_NEAR(img.row(20)[3 * x], 0.2 * double(env_r), 1e-5) << "x " << x;
    }
  }
  EXPECT_GE(ring, 4);
}

TEST_P(ShaderTest, WithoutBackgroundOnlyTheObjectIsLit) {
  const uint8_t texel[4] = {200, 100, 50, 129};
  const CubeMap cube = cube_of(test::uniform_environment(32, 16, texel), 8);
  EnvmapSettings s = small_view(32, 32, EnvmapMode::exact);
  s.background = false;
  FloatImage img;
  EnvmapRenderer(s, kernels()).render(cube, 0.0, img);
  EXPECT_EQ(img.row(0)[0], 0.0f);
  EXPECT_GT(img.row(16)[3 * 16], 0.0f);
}

INSTANTIATE_TEST_SUITE_P(Isa, ShaderTest, ::testing::ValuesIn(supported_kernel_isas()),
                         [](const auto& param_info) {
                           return std::string(to_string(param_info.param));
                         });

// A 64x64 frame of the procedural sky, tone mapped, against the committed one. Regenerate
// with HDRCAST_UPDATE_GOLDEN=1 after an intended change (and say why in the commit).
void check_golden(EnvmapMode mode, const std::string& name) {
  FloatImage sky;
  render_sky(SkyParams{}, 256, 128, sky);
  RgbeImage env;
  encode_rgbe_image(sky, env);
  const CubeMap cube = cube_of(env, 32);
  EnvmapSettings s = small_view(64, 64, mode);
  s.object.reflectivity = 0.6;
  FloatImage img;
  EnvmapRenderer(s, envmap_kernels(KernelIsa::scalar)).render(cube, 1.5, img);
  const auto rgbx = tone_mapped(img, mode);
  std::vector<uint8_t> rgb;
  for (size_t i = 0; i < rgbx.size(); i += 4)
    rgb.insert(rgb.end(), rgbx.begin() + long(i), rgbx.begin() + long(i) + 3);
  const std::string path = test::data_dir() + "/golden/" + name;
  const std::string header = "P6\n64 64\n255\n";
  if (std::getenv("HDRCAST_UPDATE_GOLDEN")) {
    std::ofstream f(path, std::ios::binary);
    f << header;
    f.write(reinterpret_cast<const char*>(rgb.data()), long(rgb.size()));
  }
  const std::string text = test::read_file_text(path);
  ASSERT_FALSE(text.empty()) << path;
  const std::vector<uint8_t> file(text.begin(), text.end());
  ASSERT_EQ(file.size(), header.size() + rgb.size());
  int worst = 0;
  size_t differ = 0;
  for (size_t i = 0; i < rgb.size(); ++i) {
    const int d = std::abs(int(rgb[i]) - int(file[header.size() + i]));
    worst = std::max(worst, d);
    differ += d != 0;
  }
  // Tolerance: libm's sin/cos in the sky generator may round differently elsewhere.
  EXPECT_LE(worst, 2) << name;
  EXPECT_LE(differ, rgb.size() / 100) << name;
}

TEST(ShaderGolden, Mirror64) {
  check_golden(EnvmapMode::mirror, "envmap_mirror_64.ppm");
}
TEST(ShaderGolden, Exact64) {
  check_golden(EnvmapMode::exact, "envmap_exact_64.ppm");
}

}  // namespace
}  // namespace hdrcast
