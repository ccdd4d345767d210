// Our PIZ decoder against OpenEXR's own: every chunk of files in every layout PIZ meets (half,
// float and uint channels, one to five of them, widths and heights around the SIMD and chunk
// sizes, smooth, flat and noisy pictures, 14- and 16-bit wavelets, long codes) undone by both
// from the same bytes, bit for bit, on each kernel; the SSE2 wavelet against the scalar one on
// every small shape; and corrupt chunks refused with their reason, never a crash.
#include "image_io/piz_decode.h"

#include <OpenEXR/openexr.h>
#include <OpenImageIO/imageio.h>
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "image_io/piz_huffman.h"
#include "image_io/piz_wavelet.h"
#include "support/test_support.h"

namespace hdrcast {
namespace {

// One chunk as the file holds it, OpenEXR's own decoding of it, and its channels.
struct Chunk {
  std::vector<uint8_t> packed;
  std::vector<uint8_t> openexr;  // OpenEXR's unpacked bytes (empty: stored as it is)
  std::vector<PizChannel> channels;
  int start_y = 0, lines = 0;
};

// Every chunk of part 0 of a scanline PIZ file, through OpenEXR's core: the packed bytes, and
// its decoder's output (read and decompress only).
std::vector<Chunk> chunks_of(const std::string& path) {
  std::vector<Chunk> chunks;
  exr_context_t ctx = nullptr;
  exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
  EXPECT_EQ(exr_start_read(&ctx, path.c_str(), &init), EXR_ERR_SUCCESS) << path;
  if (!ctx) return chunks;
  exr_compression_t compression;
  EXPECT_EQ(exr_get_compression(ctx, 0, &compression), EXR_ERR_SUCCESS);
  EXPECT_EQ(compression, EXR_COMPRESSION_PIZ) << path;
  int per_chunk = 0;
  exr_get_scanlines_per_chunk(ctx, 0, &per_chunk);
  exr_attr_box2i_t dw;
  exr_get_data_window(ctx, 0, &dw);
  for (int y = dw.min.y; y <= dw.max.y; y += per_chunk) {
    exr_chunk_info_t ci;
    EXPECT_EQ(exr_read_scanline_chunk_info(ctx, 0, y, &ci), EXR_ERR_SUCCESS);
    Chunk c;
    c.packed.resize(ci.packed_size);
    EXPECT_EQ(exr_read_chunk(ctx, 0, &ci, c.packed.data()), EXR_ERR_SUCCESS);
    c.start_y = ci.start_y;
    c.lines = ci.height;
    exr_decode_pipeline_t d = EXR_DECODE_PIPELINE_INITIALIZER;
    EXPECT_EQ(exr_decoding_initialize(ctx, 0, &ci, &d), EXR_ERR_SUCCESS);
    for (int k = 0; k < d.channel_count; ++k)
      c.channels.push_back({d.channels[k].width, d.channels[k].height,
                            d.channels[k].bytes_per_element, d.channels[k].y_samples});
    if (ci.packed_size != ci.unpacked_size) {
      EXPECT_EQ(exr_decoding_choose_default_routines(ctx, 0, &d), EXR_ERR_SUCCESS);
      d.unpack_and_convert_fn = nullptr;  // OpenEXR's decompressed bytes, as they are
      EXPECT_EQ(exr_decoding_run(ctx, 0, &d), EXR_ERR_SUCCESS);
      const auto* u = static_cast<const uint8_t*>(d.unpacked_buffer);
      c.openexr.assign(u, u + ci.unpacked_size);
    }
    exr_decoding_destroy(ctx, &d);
    chunks.push_back(std::move(c));
  }
  exr_finish(&ctx);
  return chunks;
}

// How many 16-bit values a chunk's bitmap says it uses (0 always among them): above 2^14, its
// wavelet is the 16-bit one.
int values_used(const std::vector<uint8_t>& packed) {
  const int first = packed[0] | packed[1] << 8, last = packed[2] | packed[3] << 8;
  int used = 1;
  for (int b = first; b <= last; ++b) used += __builtin_popcount(packed[size_t(4 + b - first)]);
  return used - ((first == 0 && last >= 0 && (packed[4] & 1)) ? 1 : 0);
}

// Our undoing of `c` on `isa` against OpenEXR's bytes; `what` names it in a failure.
void expect_openexrs_bytes(const Chunk& c, KernelIsa isa, const std::string& what) {
  std::vector<uint8_t> ours(c.openexr.size() + 8, 0xEE);
  const char* why = nullptr;
  ASSERT_TRUE(undo_piz(c.packed.data(), c.packed.size(), c.channels.data(), int(c.channels.size()),
                       c.start_y, c.lines, ours.data(), c.openexr.size(), isa, &why))
      << what << ": " << why;
  ASSERT_TRUE(std::equal(c.openexr.begin(), c.openexr.end(), ours.begin()))
      << what << ", " << to_string(isa);
  ASSERT_EQ(ours[c.openexr.size()], 0xEE) << what << ": wrote past the chunk";
}

enum class Picture { steps, flat, ramp, noise, renderer };

// A picture of `channels` channels: a few values in steps (which PIZ shrinks at any size), one
// flat value (runs), a ramp through 30 octaves in every 32 lines (some 30 000 half values a
// chunk: the 16-bit wavelet), noise (which PIZ cannot shrink), or a renderer's (flat sky, light,
// a noisy lower half).
std::vector<float> picture(Picture kind, int w, int h, int channels, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  std::vector<float> px(size_t(w) * size_t(h) * size_t(channels));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < channels; ++c) {
        float v = 0;
        const float light = 0.02f + 3.0f * float(x + 1) / float(w) * float(c + 1);
        switch (kind) {
          case Picture::steps:
            v = 0.5f + 0.125f * float((x / 3 + y / 2 + c) % 8);
            break;
          case Picture::flat:
            v = 0.75f;
            break;
          case Picture::ramp:
            v = std::exp2(-15.0f + 30.0f * float((y % 32) * w + x) / float(32 * w) +
                          0.1f * float(c));
            break;
          case Picture::noise:
            v = std::ldexp(unit(rng), int(unit(rng) * 40.0f) - 20);
            break;
          case Picture::renderer:
            v = y < h / 4 ? 0.8f : y < h / 2 ? light : light * (0.5f + 40.0f * unit(rng));
            break;
        }
        px[(size_t(y) * size_t(w) + size_t(x)) * size_t(channels) + size_t(c)] = v;
      }
  return px;
}

struct Layout {
  int width, height;
  std::vector<std::string> channels;
  OIIO::TypeDesc type;
  Picture picture;
  std::vector<OIIO::TypeDesc> formats = {};  // per channel, when they differ
};

std::string write_piz(const Layout& l, const std::string& name) {
  const std::string path = test::temp_path(name);
  OIIO::ImageSpec spec(l.width, l.height, int(l.channels.size()), l.type);
  spec.channelnames = l.channels;
  if (!l.formats.empty()) spec.channelformats = l.formats;
  spec.attribute("compression", "piz");
  const std::vector<float> px = picture(l.picture, l.width, l.height, int(l.channels.size()),
                                        uint32_t(l.width * 131 + l.height));
  auto out = OIIO::ImageOutput::create(path);
  EXPECT_TRUE(out && out->open(path, spec)) << OIIO::geterror();
  EXPECT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, px.data())) << out->geterror();
  EXPECT_TRUE(out->close());
  return path;
}

std::vector<Layout> layouts() {
  const OIIO::TypeDesc half = OIIO::TypeDesc::HALF, flt = OIIO::TypeDesc::FLOAT,
                       uint = OIIO::TypeDesc::UINT;
  std::vector<Layout> all;
  for (int w : {1, 2, 3, 7, 8, 9, 15, 16, 17, 33, 200})
    for (int h : {1, 2, 5, 31, 32, 33, 70})
      for (Picture p : {Picture::steps, Picture::flat})
        all.push_back({w, h, {"R", "G", "B"}, half, p});
  for (Picture p : {Picture::steps, Picture::flat, Picture::noise, Picture::renderer}) {
    all.push_back({300, 40, {"R", "G", "B"}, half, p});
    all.push_back({300, 40, {"R", "G", "B"}, flt, p});
    all.push_back({97, 35, {"A", "B", "G", "R"}, half, p});
    all.push_back({61, 33, {"Y"}, half, p});
    all.push_back({45, 34, {"R", "G", "B"}, uint, p});
  }
  all.push_back({1920, 64, {"R", "G", "B"}, half, Picture::ramp});
  all.push_back({123,
                 40,
                 {"B", "G", "R", "Z", "mask"},
                 half,
                 Picture::renderer,
                 {half, half, half, flt, uint}});
  return all;
}

TEST(PizWavelet, Sse2GivesTheScalarValuesForEveryShape) {
  std::mt19937 rng(7);
  std::vector<std::pair<int, int>> shapes;
  for (int nx = 1; nx <= 40; ++nx)
    for (int ny = 1; ny <= 34; ++ny) shapes.push_back({nx, ny});
  shapes.push_back({1920, 32});
  shapes.push_back({1921, 31});
  for (const auto& [nx, ny] : shapes)
    for (int ox : {1, 2})
      for (uint16_t max_value : {uint16_t(16383), uint16_t(65535)}) {
        std::vector<uint16_t> in(size_t(nx) * size_t(ny) * size_t(ox));
        for (uint16_t& v : in) v = uint16_t(rng() & (max_value < 16384 ? 0x3fff : 0xffff));
        std::vector<uint16_t> a = in, b = in;
        for (int j = 0; j < ox; ++j) {
          undo_piz_wavelet_scalar(a.data() + j, nx, ox, ny, ox * nx, max_value);
          undo_piz_wavelet_sse2(b.data() + j, nx, ox, ny, ox * nx, max_value);
        }
        ASSERT_EQ(a, b) << nx << " x " << ny << ", ox " << ox << ", max " << max_value;
        if (nx >= 2 && ny >= 2) {
          ASSERT_NE(a, in);  // something was undone
        }
      }
}

TEST(PizDecode, EveryChunkGivesOpenExrsOwnBytesOnEveryKernel) {
  int index = 0, compared = 0, stored = 0, most_used = 0;
  for (const Layout& l : layouts()) {
    const std::string path = write_piz(l, fmt::format("piz-{}.exr", index++));
    for (const Chunk& c : chunks_of(path)) {
      const std::string what = fmt::format("{} x {} {} ({} channels), chunk at {}", l.width,
                                           l.height, l.type.c_str(), l.channels.size(), c.start_y);
      if (c.openexr.empty()) {
        ++stored;
        continue;
      }
      for (KernelIsa isa : {KernelIsa::scalar, KernelIsa::sse2}) {
        expect_openexrs_bytes(c, isa, what);
        if (HasFatalFailure()) return;
      }
      most_used = std::max(most_used, values_used(c.packed));
      ++compared;
    }
  }
  EXPECT_GT(compared, 150);
  EXPECT_GT(stored, 0);           // noise, which PIZ cannot shrink: copied as it is
  EXPECT_GT(most_used, 1 << 14);  // the ramp: the 16-bit wavelet
  RecordProperty("chunks_compared", compared);
}

// A real picture (blender-data's forest, fetched by the scripts) as half PIZ: its chunks have
// codes longer than the 12-bit table and thousands of values.
TEST(PizDecode, ARealPictureGivesOpenExrsOwnBytes) {
  const std::string forest =
      test::data_dir() + "/../../third_party_data/blender-studiolights/forest.exr";
  auto in = OIIO::ImageInput::open(forest);
  if (!in) GTEST_SKIP() << forest << " is not there (scripts/test fetches it)";
  const OIIO::ImageSpec spec_in = in->spec();
  std::vector<float> px(size_t(spec_in.width) * size_t(spec_in.height) * 3);
  ASSERT_TRUE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, px.data()));
  const std::string path = test::temp_path("piz-forest.exr");
  OIIO::ImageSpec spec(spec_in.width, spec_in.height, 3, OIIO::TypeDesc::HALF);
  spec.attribute("compression", "piz");
  auto out = OIIO::ImageOutput::create(path);
  ASSERT_TRUE(out && out->open(path, spec) && out->write_image(OIIO::TypeDesc::FLOAT, px.data()) &&
              out->close());
  int compared = 0;
  for (const Chunk& c : chunks_of(path)) {
    if (c.openexr.empty()) continue;
    for (KernelIsa isa : {KernelIsa::scalar, KernelIsa::sse2}) {
      expect_openexrs_bytes(c, isa, fmt::format("forest, chunk at {}", c.start_y));
      if (HasFatalFailure()) return;
    }
    ++compared;
  }
  EXPECT_GT(compared, 10);
}

TEST(PizDecode, PlacedChannelsAreTheUnpackedBytesAtTheirPlaces) {
  const Layout l = {123,
                    40,
                    {"B", "G", "R", "Z", "mask"},
                    OIIO::TypeDesc::HALF,
                    Picture::renderer,
                    {OIIO::TypeDesc::HALF, OIIO::TypeDesc::HALF, OIIO::TypeDesc::HALF,
                     OIIO::TypeDesc::FLOAT, OIIO::TypeDesc::UINT}};
  const std::string path = write_piz(l, "piz-placed.exr");
  int chunks_placed = 0;
  for (const Chunk& c : chunks_of(path)) {
    if (c.openexr.empty()) continue;  // stored as it is: OpenEXR's to unpack
    ++chunks_placed;
    // Interleaved as the chunk reader asks: every channel but "mask" (skipped), each at its
    // offset in a pixel of 2 + 2 + 2 + 4 bytes.
    const int pixel = 10, width = l.width;
    std::vector<uint8_t> rows(size_t(pixel) * size_t(width) * size_t(c.lines), 0xEE);
    std::vector<PizChannel> channels = c.channels;
    const int offsets[] = {0, 2, 4, 6, -1};  // B, G, R, Z, mask (sorted by name as stored)
    for (size_t k = 0; k < channels.size(); ++k) {
      if (offsets[k] < 0) continue;
      channels[k].place = rows.data() + offsets[k];
      channels[k].pixel_stride = pixel;
      channels[k].line_stride = pixel * width;
    }
    const char* why = nullptr;
    ASSERT_TRUE(undo_piz(c.packed.data(), c.packed.size(), channels.data(), int(channels.size()),
                         c.start_y, c.lines, nullptr, c.openexr.size(), KernelIsa::sse2, &why))
        << why;
    // The unpacked layout: line by line, channel by channel.
    size_t at = 0;
    for (int y = 0; y < c.lines; ++y)
      for (size_t k = 0; k < channels.size(); ++k) {
        const int bytes = channels[k].bytes_per_sample;
        for (int x = 0; x < width; ++x, at += size_t(bytes)) {
          if (offsets[k] < 0) continue;
          const uint8_t* placed = rows.data() + size_t(y) * size_t(pixel * width) +
                                  size_t(x) * size_t(pixel) + size_t(offsets[k]);
          ASSERT_TRUE(std::equal(placed, placed + bytes, c.openexr.begin() + ptrdiff_t(at)))
              << "line " << y << ", channel " << k << ", x " << x;
        }
      }
    ASSERT_EQ(at, c.openexr.size());
  }
  EXPECT_GT(chunks_placed, 0);
}

// `c` as undo_piz and undo_two_piz take it, from `packed` (`size` of its bytes) into `out`.
PizChunk piz_chunk(const Chunk& c, const uint8_t* packed, size_t size, std::vector<uint8_t>& out) {
  out.assign(c.openexr.size(), 0);
  return {packed,    size,    c.channels.data(), int(c.channels.size()),
          c.start_y, c.lines, out.data(),        out.size()};
}

// Every compressed chunk of several layouts, undone two at a time (the pairs mixing layouts),
// gives each chunk's OpenEXR bytes; a corrupt one in a pair fails alone.
TEST(PizDecode, TwoChunksAtOnceGiveWhatEachGivesAlone) {
  const OIIO::TypeDesc half = OIIO::TypeDesc::HALF, flt = OIIO::TypeDesc::FLOAT;
  std::vector<Chunk> all;
  int index = 0;
  for (const Layout& l : {Layout{300, 70, {"R", "G", "B"}, half, Picture::renderer},
                          Layout{97, 35, {"A", "B", "G", "R"}, half, Picture::steps},
                          Layout{200, 65, {"R", "G", "B"}, flt, Picture::steps},
                          Layout{1920, 64, {"R", "G", "B"}, half, Picture::ramp}})
    for (Chunk& c : chunks_of(write_piz(l, fmt::format("piz-two-{}.exr", index++))))
      if (!c.openexr.empty()) all.push_back(std::move(c));
  ASSERT_GT(all.size(), 6u);
  for (size_t i = 0; i + 1 < all.size(); ++i) {
    const Chunk& x = all[i];
    const Chunk& y = all[i + 1];
    for (KernelIsa isa : {KernelIsa::scalar, KernelIsa::sse2}) {
      std::vector<uint8_t> ox, oy;
      PizChunk a = piz_chunk(x, x.packed.data(), x.packed.size(), ox);
      PizChunk b = piz_chunk(y, y.packed.data(), y.packed.size(), oy);
      undo_two_piz(a, b, isa);
      ASSERT_TRUE(a.ok && b.ok) << i << ": " << (a.why ? a.why : "") << (b.why ? b.why : "");
      ASSERT_EQ(ox, x.openexr) << "pair " << i << ", first";
      ASSERT_EQ(oy, y.openexr) << "pair " << i << ", second";
    }
  }
  // The second of a pair cut short: it fails with its reason, the first is whole.
  const Chunk& x = all[0];
  const Chunk& y = all[1];
  std::vector<uint8_t> ox, oy;
  PizChunk a = piz_chunk(x, x.packed.data(), x.packed.size(), ox);
  PizChunk b = piz_chunk(y, y.packed.data(), y.packed.size() - 3, oy);
  undo_two_piz(a, b, KernelIsa::sse2);
  EXPECT_TRUE(a.ok);
  EXPECT_EQ(ox, x.openexr);
  EXPECT_FALSE(b.ok);
  EXPECT_NE(b.why, nullptr);
  // And the first of a pair flipped in its Huffman bits until it fails, the second whole.
  std::vector<uint8_t> bad = x.packed;
  for (size_t k = bad.size() / 2; k < bad.size() / 2 + 16; ++k) bad[k] ^= 0x5a;
  a = piz_chunk(x, bad.data(), bad.size(), ox);
  b = piz_chunk(y, y.packed.data(), y.packed.size(), oy);
  undo_two_piz(a, b, KernelIsa::sse2);
  EXPECT_FALSE(a.ok);
  EXPECT_TRUE(b.ok);
  EXPECT_EQ(oy, y.openexr);
}

// A real chunk's bytes with a change, undone: false with a reason, or true; never a crash.
bool undo(const Chunk& c, const std::vector<uint8_t>& packed, const char** why) {
  std::vector<uint8_t> out(c.openexr.size());
  *why = nullptr;
  const bool ok = undo_piz(packed.data(), packed.size(), c.channels.data(), int(c.channels.size()),
                           c.start_y, c.lines, out.data(), out.size(), KernelIsa::sse2, why);
  if (!ok) {
    EXPECT_NE(*why, nullptr);
  }
  return ok;
}

void store32(std::vector<uint8_t>& b, size_t at, uint32_t v) {
  for (int i = 0; i < 4; ++i) b[at + size_t(i)] = uint8_t(v >> (8 * i));
}

TEST(PizDecode, ACorruptChunkIsRefusedWithItsReason) {
  const Layout l = {300, 40, {"R", "G", "B"}, OIIO::TypeDesc::HALF, Picture::renderer};
  const std::vector<Chunk> chunks = chunks_of(write_piz(l, "piz-corrupt.exr"));
  ASSERT_FALSE(chunks.empty());
  const Chunk& c = chunks[0];
  ASSERT_FALSE(c.openexr.empty());
  const char* why = nullptr;
  ASSERT_TRUE(undo(c, c.packed, &why)) << why;

  // Cut short anywhere: always refused (a shorter chunk cannot hold the same values).
  for (size_t n = 0; n < c.packed.size(); n += n < 64 ? 1 : 97)
    EXPECT_FALSE(
        undo(c, std::vector<uint8_t>(c.packed.begin(), c.packed.begin() + ptrdiff_t(n)), &why))
        << n << " bytes";

  // The bitmap's range past its 8192 bytes.
  std::vector<uint8_t> b = c.packed;
  b[2] = 0x00;
  b[3] = 0x20;  // last = 8192
  EXPECT_FALSE(undo(c, b, &why));
  EXPECT_STREQ(why, "the bitmap's range is past its 8192 bytes");

  // Where the Huffman block starts: after the range, its bitmap bytes and its length.
  const size_t first = size_t(c.packed[0] | c.packed[1] << 8);
  const size_t last = size_t(c.packed[2] | c.packed[3] << 8);
  const size_t huffman = 4 + (first <= last ? last - first + 1 : 0) + 4;
  b = c.packed;
  store32(b, huffman - 4, uint32_t(c.packed.size()));  // longer than the chunk
  EXPECT_FALSE(undo(c, b, &why));
  EXPECT_STREQ(why, "the Huffman block is cut short");

  b = c.packed;
  store32(b, huffman + 4, 5);  // the largest symbol below the smallest
  store32(b, huffman, 6);
  EXPECT_FALSE(undo(c, b, &why));
  EXPECT_STREQ(why, "the code table's symbol range is impossible");

  b = c.packed;
  store32(b, huffman + 12,
          uint32_t(c.packed[huffman + 12] | c.packed[huffman + 13] << 8 |
                   c.packed[huffman + 14] << 16 | c.packed[huffman + 15] << 24) -
              1);  // one bit fewer than the codes take
  EXPECT_FALSE(undo(c, b, &why));

  // Every byte of the packed code lengths changed in turn (they follow the 20-byte header, which
  // gives their length): refused as an incomplete code, a run past the table, or a stream that
  // no longer fits.
  const size_t table_bytes = size_t(c.packed[huffman + 8] | c.packed[huffman + 9] << 8);
  ASSERT_GT(table_bytes, 4u);
  int table_refused = 0;
  for (size_t at = huffman + 20; at < huffman + 20 + table_bytes; ++at) {
    b = c.packed;
    b[at] ^= 0x24;
    table_refused += undo(c, b, &why) ? 0 : 1;
  }
  // All but a change that swaps two lengths (a complete code still, of the same bits).
  EXPECT_GT(table_refused, int(table_bytes) * 9 / 10);

  // Flipped bits through the data: refused or decoded to some values, never past the buffers
  // (AddressSanitizer watches).
  std::mt19937 rng(3);
  int refused = 0;
  for (int i = 0; i < 400; ++i) {
    b = c.packed;
    b[huffman + 20 + rng() % (b.size() - huffman - 20)] ^= uint8_t(1u << (rng() % 8));
    refused += undo(c, b, &why) ? 0 : 1;
  }
  // A flip that only swaps two codes of a length, or that the codes after it resynchronise
  // from, decodes to other values in the same bits, as it does for OpenEXR.
  EXPECT_GT(refused, 100);
}

TEST(PizHuffman, ARunBeforeAnyValueAndAnEmptyBlockAreRefused) {
  // A code of two symbols, 0 and the run symbol 1 (lengths 1 and 1): bits "1" is a run first.
  std::vector<uint8_t> block(20, 0);
  store32(block, 0, 0);   // smallest symbol
  store32(block, 4, 1);   // largest: the run symbol
  store32(block, 12, 9);  // bits: the run's code and its 8-bit length
  block.push_back(0x04);  // lengths 1, 1 in 6 bits each: 000001 000001 (+ 4 bits of padding)
  block.push_back(0x10);
  block.push_back(0x80 | 0x01);  // "1" (run), then 8 bits of length 0000001(1) ...
  block.push_back(0x80);
  std::vector<uint16_t> out(4);
  const char* why = nullptr;
  EXPECT_FALSE(decode_piz_huffman(block.data(), block.size(), out.data(), out.size(), &why));
  EXPECT_STREQ(why, "a run with no value before it");
  EXPECT_TRUE(decode_piz_huffman(block.data(), 10, out.data(), 0, &why));  // nothing expected
  EXPECT_FALSE(decode_piz_huffman(block.data(), 10, out.data(), 1, &why));
  EXPECT_STREQ(why, "the Huffman block is shorter than its header");
}

}  // namespace
}  // namespace hdrcast
