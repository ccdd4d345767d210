// The environment-mapping pixel shader, written once over a lane type in the shading layer,
// as the article's ps_2_0 effect and the SDK's HDRFormats ScenePS write it. Included by the
// envmap kernel files only; everything here is in the ISA's namespace (simd/isa_namespace.h).
#pragma once

#include "envmap/kernels.h"
#include "envmap/shading.h"
#include "simd/isa_namespace.h"
#include "simd/lanes_scalar.h"

namespace hdrcast {
inline namespace HDRCAST_ISA_NAMESPACE {
namespace {
namespace shading {

// Vectors an envmap kernel runs a step as independent chains (simd/lanes_pair.h ChainLanes): the
// shader is one long dependent chain a pixel. `hdrcast bench shade`, sphere 1080p on a Zen 5
// core, four chains against two in two alternating runs: mirror 1.39-1.42x (AVX-512),
// 1.49-1.50x (AVX2), 1.42-1.44x (SSE2); exact 1.22-1.42x, 1.21-1.36x, 1.23-1.36x.
constexpr int kEnvmapChains = 4;

// A uniform vector of the frame.
template <class V>
HDRCAST_INLINE float3<V> uniform3(const double v[3]) {
  return float3<V>(v);
}

// texCUBE's addressing: the face a direction falls on (largest component; ties x, y, z) and
// the face coordinates u, v in [0, 1]. `face_base` is the face's first texel word.
template <class V>
struct CubeCoords {
  Int<V> face_base;
  Float<V> u, v;
};

template <class V>
HDRCAST_INLINE CubeCoords<V> cube_coords(const float3<V>& d, int stride) {
  const Float<V> ax = abs(d.x), ay = abs(d.y), az = abs(d.z);
  const Mask<V> x_major = ax >= ay && ax >= az;
  const Mask<V> y_major = and_not(x_major, ay >= az);
  // The major component m picks the face pair, its sign the face in the pair (-0 counts as
  // negative; only the zero vector has it) and the flips of the face table:
  //   x: sc = -z (negative: z), tc = -y;  y: sc = x, tc = z (negative: -z);
  //   z: sc = x (negative: -x), tc = -y.
  const Float<V> m = select(x_major, d.x, select(y_major, d.y, d.z));
  const Mask<V> negative = sign_bit(m);
  const int32_t f = stride * stride;
  const Int<V> pair = select(x_major, Int<V>{V::seti(0)},
                             select(y_major, Int<V>{V::seti(2 * f)}, Int<V>{V::seti(4 * f)}));
  const Int<V> face_base = select(negative, Int<V>{V::addi(pair.v, V::seti(f))}, pair);
  const Float<V> sc = flip_if(and_not(y_major, negative), select(x_major, negate(d.z), d.x));
  const Float<V> tc = select(y_major, flip_if(negative, d.z), negate(d.y));
  const Float<V> inv = Float<V>(1.0f) / abs(m);
  return {face_base, (sc * inv + 1.0) * 0.5, (tc * inv + 1.0) * 0.5};
}

template <class V>
HDRCAST_INLINE Int<V> add(Int<V> a, Int<V> b) {
  return {V::addi(a.v, b.v)};
}

// An 8-bit texture channel as the texture unit returns it: byte / 255.
template <class V>
HDRCAST_INLINE Float<V> unorm8(Int<V> word, int byte) {
  return to_float(Int<V>{V::andi(V::srl(word.v, 8 * byte), V::seti(0xff))}) / 255.0;
}

// texCUBE with point filtering on the RGBE8 cube (filtering encoded texels is wrong).
template <class V>
HDRCAST_INLINE float4<V> texCUBE(const CubeMap& cube, const float3<V>& dir) {
  const CubeCoords<V> c = cube_coords(dir, cube.stride);
  const Float<V> last(cube.face - 1);
  const Float<V> tx = trunc(max(min(c.u * double(cube.face), last), Float<V>(0.0f)));
  const Float<V> ty = trunc(max(min(c.v * double(cube.face), last), Float<V>(0.0f)));
  const Int<V> texel = add(c.face_base, to_int((ty + 1.0) * double(cube.stride) + tx + 1.0));
  const Int<V> word{V::gather_i(reinterpret_cast<const int32_t*>(cube.rgbe.data()), texel.v)};
  return {unorm8(word, 0), unorm8(word, 1), unorm8(word, 2), unorm8(word, 3)};
}

// The article's DecodeRGBE8, line for line.
template <class V>
HDRCAST_INLINE float3<V> DecodeRGBE8(const float4<V>& rgbe) {
  const Float<V> fExp = rgbe.w * 255.0 - 128.0;
  return rgbe.xyz() * exp2(fExp);
}

// The exact mode's fetch: Radiance-decoded texels, bilinear within the bordered face.
template <class V>
HDRCAST_INLINE float3<V> texCUBE_bilinear(const CubeMap& cube, const float3<V>& dir) {
  const CubeCoords<V> c = cube_coords(dir, cube.stride);
  const Float<V> hi(cube.face + 0.5f), lo(0.5f);
  const Float<V> s = max(min(c.u * double(cube.face) + 0.5, hi), lo);  // bordered texel coordinates
  const Float<V> t = max(min(c.v * double(cube.face) + 0.5, hi), lo);
  const Float<V> s0 = trunc(s), t0 = trunc(t);  // s, t >= 1/2
  const Float<V> fs = s - s0, ft = t - t0;
  const Int<V> i00 = add(c.face_base, to_int(t0 * double(cube.stride) + s0));
  const Int<V> one{V::seti(1)}, down{V::seti(cube.stride)};
  const Int<V> i01 = add(i00, one), i10 = add(i00, down), i11 = add(i10, one);
  const float* base = cube.linear.data();
  auto tap = [base](Int<V> i) HDRCAST_LAMBDA_INLINE {
    const typename V::I k = V::addi(V::sll(i.v, 1), i.v);  // 3 floats a texel
    return float3<V>{Float<V>{V::gather_f(base, k)}, Float<V>{V::gather_f(base + 1, k)},
                     Float<V>{V::gather_f(base + 2, k)}};
  };
  return lerp(lerp(tap(i00), tap(i01), fs), lerp(tap(i10), tap(i11), fs), ft);
}

// HDRFormats' ScenePS: the model colour lit from above, blended with the environment.
template <class V>
HDRCAST_INLINE float3<V> ScenePS(const float3<V>& N, const float3<V>& env,
                                 const float3<V>& modelColor, Float<V> reflectivity) {
  return lerp(saturate(modelColor * N.y), env, reflectivity);
}

// Where the ray o + t d (d unit) meets the object, and the normal there.
template <class V>
struct Hit {
  Mask<V> mask;
  float3<V> normal;
};

template <class V>
HDRCAST_INLINE Hit<V> hit_sphere(const float3<V>& o, const float3<V>& d, Float<V> c,
                                 double radius) {
  const Float<V> b = dot(o, d);
  const Float<V> disc = b * b - c;  // c = |o|^2 - r^2, a uniform
  const Mask<V> mask = disc >= 0.0;
  const Float<V> t = -b - sqrt(max(disc, Float<V>(0.0f)));
  return {mask, (o + d * t) * Float<V>(1.0 / radius)};
}

// The torus (ring radius R in the y = 0 plane, tube r) by sphere tracing its distance field
// inside the bounding sphere; a lane stops once it is within `eps` of the surface.
template <class V>
HDRCAST_INLINE Hit<V> hit_torus(const float3<V>& o, const float3<V>& d, Float<V> c_bound, double R,
                                double r) {
  const Float<V> b = dot(o, d);
  const Float<V> disc = b * b - c_bound;
  Mask<V> active = disc >= 0.0;
  Mask<V> hit = and_not(active, active);  // none yet
  Float<V> t = -b - sqrt(max(disc, Float<V>(0.0f)));
  const Float<V> t_end = -b + sqrt(max(disc, Float<V>(0.0f)));
  const double eps = 1e-4 * r;
  for (int i = 0; i < 96 && any(active); ++i) {
    const float3<V> p = o + d * t;
    const Float<V> q = sqrt(p.x * p.x + p.z * p.z) - R;
    const Float<V> dist = sqrt(q * q + p.y * p.y) - r;
    const Mask<V> close = dist < eps;
    hit = hit || (active && close);
    active = and_not(close, active);
    t = select(active, t + dist, t);
    active = active && (t <= t_end);
  }
  const float3<V> p = o + d * t;
  const Float<V> ring = Float<V>(R) / max(sqrt(p.x * p.x + p.z * p.z), Float<V>(1e-20f));
  return {hit, normalize(float3<V>{p.x - p.x * ring, p.y, p.z - p.z * ring})};
}

// One group of pixels starting at column x of a row whose ray directions are
// row_dir + right * ndc_x.
template <class V, bool Exact, class Out>
HDRCAST_INLINE void shade_group(const ShadeParams& p, const CubeMap& cube, int x,
                                const float3<V>& row_dir, Out* out) {
  const float3<V> eye = uniform3<V>(p.eye), right = uniform3<V>(p.right);
  const Float<V> px = Float<V>{V::lane_offsets()} + Float<V>(x);
  const Float<V> ndc_x = (px + 0.5) * (2.0 / p.width) - 1.0;
  const float3<V> viewVec = normalize(row_dir + right * ndc_x);
  const double o2 = p.eye[0] * p.eye[0] + p.eye[1] * p.eye[1] + p.eye[2] * p.eye[2];
  const Hit<V> h =
      p.shape == ShapeKind::sphere
          ? hit_sphere(eye, viewVec, Float<V>(o2 - p.radius * p.radius), p.radius)
          : hit_torus(eye, viewVec,
                      Float<V>(o2 - (p.radius + p.minor_radius) * (p.radius + p.minor_radius)),
                      p.radius, p.minor_radius);
  // One fetch a pixel: the reflection on the object, the view ray in the background.
  const float3<V> R = reflect(viewVec, h.normal);
  const float3<V> look = select(h.mask, R, viewVec);
  float3<V> env;
  if constexpr (Exact)
    env = texCUBE_bilinear(cube, look);
  else
    env = DecodeRGBE8(texCUBE(cube, look));
  const float3<V> object =
      ScenePS(h.normal, env, uniform3<V>(p.model_color), Float<V>(p.reflectivity));
  const float3<V> back = p.background ? env : float3<V>{0.0f, 0.0f, 0.0f};
  const float3<V> c = select(h.mask, object, back);
  V::store_rgb(out, c.x.v, c.y.v, c.z.v);
}

template <class V, bool Exact, class Out>
void shade_span(const ShadeParams& p, const CubeMap& cube, int y, int x_begin, int x_end,
                Out* rgb) {
  const Float<V> ndc_y = 1.0 - (Float<V>(y) + 0.5) * (2.0 / p.height);
  const float3<V> row_dir = uniform3<V>(p.forward) + uniform3<V>(p.up) * ndc_y;
  int x = x_begin;
  for (; x + V::width <= x_end; x += V::width)
    shade_group<V, Exact>(p, cube, x, row_dir, rgb + 3 * size_t(x));
  if constexpr (V::width > 1)
    if (x < x_end) shade_span<ScalarLanes, Exact>(p, cube, y, x, x_end, rgb);
}

// A row on lanes V, the remainder on the scalar lanes: every pixel computed the same way.
template <class V, class Out>
void shade_row_body(const ShadeParams& p, const CubeMap& cube, int y, Out* rgb) {
  if (p.mode == EnvmapMode::exact)
    shade_span<V, true>(p, cube, y, 0, p.width, rgb);
  else
    shade_span<V, false>(p, cube, y, 0, p.width, rgb);
}

}  // namespace shading
}  // namespace
}  // namespace HDRCAST_ISA_NAMESPACE
}  // namespace hdrcast
