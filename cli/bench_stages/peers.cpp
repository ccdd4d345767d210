// stb_image compiled for HDR only, with an allocator that hands back the same block each call.
#include "bench_stages/peers.h"

#include <cstdlib>
#include <cstring>

namespace {

// One cached block: stb_image allocates the output and a scanline buffer per call; both come
// from here and go back here, so steady-state calls touch only warm pages.
struct ReusePool {
  static constexpr int kSlots = 4;
  void* block[kSlots] = {};
  size_t size[kSlots] = {};
  bool used[kSlots] = {};

  void* alloc(size_t n) {
    for (int i = 0; i < kSlots; ++i)
      if (!used[i] && block[i] && size[i] >= n) {
        used[i] = true;
        return block[i];
      }
    for (int i = 0; i < kSlots; ++i)
      if (!used[i]) {
        std::free(block[i]);
        block[i] = std::malloc(n);
        size[i] = n;
        used[i] = true;
        return block[i];
      }
    return std::malloc(n);  // more live blocks than slots: plain malloc
  }
  void release(void* p) {
    if (!p) return;
    for (int i = 0; i < kSlots; ++i)
      if (block[i] == p) {
        used[i] = false;
        return;
      }
    std::free(p);
  }
  void* grow(void* p, size_t n) {
    if (!p) return alloc(n);
    for (int i = 0; i < kSlots; ++i)
      if (block[i] == p) {
        if (size[i] >= n) return p;
        void* q = std::realloc(p, n);
        block[i] = q;
        size[i] = n;
        return q;
      }
    return std::realloc(p, n);
  }
};

ReusePool pool;

void* pool_malloc(size_t n) {
  return pool.alloc(n);
}
void pool_free(void* p) {
  pool.release(p);
}
[[maybe_unused]] void* pool_realloc(void* p, size_t n) {
  return pool.grow(p, n);
}

}  // namespace

#define STBI_MALLOC(sz) pool_malloc(sz)
#define STBI_REALLOC(p, sz) pool_realloc(p, sz)
#define STBI_FREE(p) pool_free(p)
#define STBI_ONLY_HDR
#define STBI_NO_STDIO
#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wall"
#pragma GCC diagnostic ignored "-Wextra"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wdouble-promotion"
#pragma GCC diagnostic ignored "-Wcast-align"
#pragma GCC diagnostic ignored "-Wnull-dereference"
#pragma GCC diagnostic ignored "-Wimplicit-fallthrough"
#include <stb_image.h>
#pragma GCC diagnostic pop

namespace hdrcast {

bool stb_image_decode(const uint8_t* data, size_t size, FloatImage* copy_out) {
  int w = 0, h = 0, n = 0;
  float* pixels = stbi_loadf_from_memory(data, int(size), &w, &h, &n, 3);
  if (!pixels) return false;
  if (copy_out) {
    copy_out->resize(w, h);
    std::memcpy(copy_out->rgb.data(), pixels, copy_out->rgb.size() * sizeof(float));
  }
  stbi_image_free(pixels);
  return true;
}

}  // namespace hdrcast
