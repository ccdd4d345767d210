// The OpenEXR frame reader (exr_frame_reader.h): the layer chosen by layer_choice.h, the data
// window read whole into a staging buffer of this thread by OpenEXR's chunk threads, then placed
// in the display window and converted to float RGB row by row.
#include "image_io/exr_frame_reader.h"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputPart.h>
#include <OpenEXR/ImfMultiPartInputFile.h>
#include <OpenEXR/ImfPartType.h>
#include <OpenEXR/ImfRgbaFile.h>
#include <OpenEXR/ImfStandardAttributes.h>
#include <OpenEXR/ImfThreading.h>
#include <fmt/format.h>
#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <cstring>
#include <iterator>
#include <mutex>
#include <string_view>
#include <thread>
#include <vector>

#include "base/exr_header_walk.h"
#include "image_io/chromaticities.h"
#include "image_io/exr_chunk_reader.h"
#include "image_io/frame_window_check.h"
#include "image_io/half_to_float.h"
#include "image_io/layer_choice.h"
#include "image_io/openimageio_module.h"

namespace hdrcast {
namespace {

// The data window and how its samples are laid out as read: `channels` interleaved a pixel,
// half or float.
struct Staging {
  int x = 0, y = 0, width = 0, height = 0;  // the data window
  int channels = 3;                         // 1 (Y), 3 (R, G, B) or 4 (RGBA from Y, RY, BY)
  bool half = true;
};

// This thread's staging buffers: kept, so a sequence's frames reuse their pages.
thread_local std::vector<uint16_t> t_halves;
thread_local std::vector<float> t_floats;
thread_local std::vector<float> t_row;

// Copies (half: converts) rows [y, y + rows) of the data window, held at `data` (interleaved,
// s.width a row), where they fall inside the display window of `out` (at full_x, full_y).
// Rows of different calls may be placed from different threads at once.
void place_rows(const Staging& s, int64_t y, int rows, const void* data, int full_x, int full_y,
                HalfRowKernel convert, FloatImage& out) {
  // In 64 bits: a window's origin may be anywhere in the 32-bit range.
  const int64_t x0 = std::max<int64_t>(s.x, full_x);
  const int64_t x1 = std::min<int64_t>(int64_t(s.x) + s.width, int64_t(full_x) + out.width);
  const int64_t y0 = std::max<int64_t>(y, full_y);
  const int64_t y1 = std::min<int64_t>(y + rows, int64_t(full_y) + out.height);
  if (x0 >= x1) return;
  const size_t run = size_t(x1 - x0), stride = size_t(s.channels);
  const auto* halves = static_cast<const uint16_t*>(data);
  const auto* floats = static_cast<const float*>(data);
  for (int64_t r = y0; r < y1; ++r) {
    const size_t at = (size_t(r - y) * size_t(s.width) + size_t(x0 - s.x)) * stride;
    float* o = out.row(int(r - full_y)) + size_t(x0 - full_x) * 3;
    if (s.channels == 3 && s.half) {
      convert(halves + at, o, run * 3);
      continue;
    }
    if (s.channels == 3) {
      std::memcpy(o, floats + at, run * 3 * sizeof(float));
      continue;
    }
    const float* in;
    if (s.half) {
      t_row.resize(run * stride);
      convert(halves + at, t_row.data(), run * stride);
      in = t_row.data();
    } else {
      in = floats + at;
    }
    for (size_t i = 0; i < run; ++i)
      for (size_t c = 0; c < 3; ++c) o[i * 3 + c] = in[i * stride + (s.channels == 1 ? 0 : c)];
  }
}

const char* type_name(Imf::PixelType t) {
  return t == Imf::HALF ? "half" : t == Imf::FLOAT ? "float" : "uint";
}

// As OpenImageIO and `oiiotool --compression` name them.
const char* compression_name(Imf::Compression c) {
  static const char* const names[] = {"none",  "rle", "zips", "zip",  "piz",
                                      "pxr24", "b44", "b44a", "dwaa", "dwab"};
  return unsigned(c) < std::size(names) ? names[c] : "unknown";
}

// One line: OpenEXR's messages may hold newlines.
std::string one_line(std::string s) {
  std::replace(s.begin(), s.end(), '\n', ' ');
  return s;
}

// Y, RY and BY back to RGB by OpenEXR's own RGBA interface (its chroma filter and the file's
// luminance weights), into this thread's half staging as RGBA; returns that staging.
const uint16_t* read_luminance_chroma(const std::string& path, const std::string& layer,
                                      Staging& s) {
  Imf::RgbaInputFile file(path.c_str(), layer, Imf::globalThreadCount());
  t_halves.resize(size_t(s.width) * size_t(s.height) * 4);
  auto* base = reinterpret_cast<Imf::Rgba*>(t_halves.data()) -
               (ptrdiff_t(s.x) + ptrdiff_t(s.y) * ptrdiff_t(s.width));
  file.setFrameBuffer(base, 1, size_t(s.width));
  file.readPixels(s.y, s.y + s.height - 1);
  s.channels = 4;
  s.half = true;
  return t_halves.data();
}

// Whether the chunk reader (exr_chunk_reader.h) reads this part: scanline, and uncompressed,
// RLE, ZIPS, ZIP or PIZ.
bool chunk_reader_reads(const Imf::Header& header) {
  const Imf::Compression c = header.compression();
  return !header.hasTileDescription() &&
         (c == Imf::NO_COMPRESSION || c == Imf::RLE_COMPRESSION || c == Imf::ZIPS_COMPRESSION ||
          c == Imf::ZIP_COMPRESSION || c == Imf::PIZ_COMPRESSION);
}

// The chosen channels into `out`, read as half when all three are half. Where the chunk reader
// reads the part, each chunk's rows are placed by the thread that decoded them, while they are
// in its cache; else OpenEXR's C++ API (which throws on error) reads the window into this
// thread's staging, placed after.
bool read_channels(Imf::MultiPartInputFile& file, const std::string& path, int part,
                   const std::vector<std::string>& names, bool all_half, Staging& s,
                   const Imath::Box2i& full, KernelIsa kernel, bool openexr_decoders,
                   FloatImage& out, std::string& error, ErrorCode& reason) {
  const HalfRowKernel convert = half_row_kernel(kernel);
  s.channels = int(names.size());
  s.half = all_half;
  if (!openexr_decoders && chunk_reader_reads(file.header(part))) {
    ChunkTarget target;
    target.x = s.x;
    target.y = s.y;
    target.width = s.width;
    target.height = s.height;
    target.half = all_half;
    target.kernel = kernel;
    target.deliver = [&](int y, int rows, const uint8_t* data) {
      place_rows(s, y, rows, data, full.min.x, full.min.y, convert, out);
    };
    return read_scanline_chunks(path, part, names, target, error, reason);
  }
  const size_t samples = size_t(s.width) * size_t(s.height) * size_t(s.channels);
  const size_t size = all_half ? 2 : 4;
  char* data;
  if (all_half) {
    t_halves.resize(samples);
    data = reinterpret_cast<char*>(t_halves.data());
  } else {
    t_floats.resize(samples);
    data = reinterpret_cast<char*>(t_floats.data());
  }
  Imf::InputPart in(file, part);
  const size_t x_stride = size * size_t(s.channels), y_stride = x_stride * size_t(s.width);
  char* base = data - ptrdiff_t(s.x) * ptrdiff_t(x_stride) - ptrdiff_t(s.y) * ptrdiff_t(y_stride);
  Imf::FrameBuffer frame;
  for (size_t c = 0; c < names.size(); ++c)
    frame.insert(names[c], Imf::Slice(all_half ? Imf::HALF : Imf::FLOAT, base + c * size, x_stride,
                                      y_stride));
  in.setFrameBuffer(frame);
  in.readPixels(s.y, s.y + s.height - 1);
  place_rows(s, s.y, s.height, data, full.min.x, full.min.y, convert, out);
  return true;
}

// OpenEXR's process-wide settings, once: its size limits, and its chunk threads, one per CPU,
// made by a thread free to run on every CPU (a thread inherits its maker's CPU set, and the
// pipeline's decode thread is pinned to one) and named as they will be.
void set_up_openexr() {
  static std::once_flag once;
  std::call_once(once, [] {
    Imf::Header::setMaxImageSize(kMaxExrSide, kMaxExrSide);
    Imf::Header::setMaxTileSize(kMaxExrSide, kMaxExrSide);
    std::thread([] {
      cpu_set_t all;
      CPU_ZERO(&all);
      const int cpus = int(std::max(1u, std::thread::hardware_concurrency()));
      for (int c = 0; c < cpus && c < CPU_SETSIZE; ++c) CPU_SET(c, &all);
      pthread_setaffinity_np(pthread_self(), sizeof all, &all);
      pthread_setname_np(pthread_self(), "hdrcast-exr");  // the name the pool's threads take
      Imf::setGlobalThreadCount(cpus);
    }).join();
  });
}

// `pixels` is set once the header is read and the pixels are being read: an exception then is
// a corrupt (or truncated) file, before it one of no frame format.
int read(const std::string& path, const FloatReadOptions& options, FloatImage& out,
         FloatFrameInfo& info, std::string& error, bool& pixels) {
  // OpenEXR keeps twice this many line buffers in flight; more measured slower end to end.
  Imf::MultiPartInputFile file(path.c_str(), Imf::globalThreadCount());
  const int parts = file.parts();
  std::vector<std::vector<std::string>> part_channels(static_cast<size_t>(parts));
  for (int p = 0; p < parts; ++p)
    for (auto it = file.header(p).channels().begin(); it != file.header(p).channels().end(); ++it)
      part_channels[size_t(p)].push_back(it.name());
  std::vector<std::string> layers;
  const ChannelChoice choice = choose_channels(part_channels, options.layer, layers);
  if (choice.part < 0) {
    error = no_colour_message(path, options.layer, parts, layers);
    return status_of(ErrorCode::format);
  }
  const Imf::Header& header = file.header(choice.part);
  if (header.hasType() && Imf::isDeepData(header.type())) {
    error = fmt::format("{}: part {} holds deep data, not a picture", path, choice.part);
    return status_of(ErrorCode::format);
  }
  const Imath::Box2i data = header.dataWindow(), full = header.displayWindow();
  const int64_t data_w = int64_t(data.max.x) - data.min.x + 1;
  const int64_t data_h = int64_t(data.max.y) - data.min.y + 1;
  const int64_t full_w = int64_t(full.max.x) - full.min.x + 1;
  const int64_t full_h = int64_t(full.max.y) - full.min.y + 1;
  if (data_w <= 0 || data_h <= 0 || full_w <= 0 || full_h <= 0) {
    error = fmt::format("{}: an empty window (data {} x {}, display {} x {})", path, data_w, data_h,
                        full_w, full_h);
    return status_of(ErrorCode::format);
  }
  if (const int refused = check_frame_windows(path, full_w, full_h, data_w, data_h, options, error))
    return refused;
  const std::vector<std::string> names = chosen_names(choice, part_channels[size_t(choice.part)]);
  bool all_half = true;
  for (size_t c = 0; c < names.size(); ++c) {
    const Imf::Channel& ch = *header.channels().findChannel(names[c]);
    all_half = all_half && ch.type == Imf::HALF;
    if (!choice.luminance_chroma && (ch.xSampling != 1 || ch.ySampling != 1)) {
      error = fmt::format("{}: channel {} is subsampled ({} x {}); only RY and BY may be", path,
                          names[c], ch.xSampling, ch.ySampling);
      return status_of(ErrorCode::format);
    }
  }
  if (choice.luminance_chroma && choice.part != 0) {
    error = fmt::format("{}: luminance/chroma (Y, RY, BY) in part {}; only part 0 is read", path,
                        choice.part);
    return status_of(ErrorCode::format);
  }
  Staging s{data.min.x, data.min.y, int(data_w), int(data_h), 3, true};
  if (!file.partComplete(choice.part)) {
    error =
        fmt::format("{}: part {} ends before its last chunk (cut short, or still being written)",
                    path, choice.part);
    return status_of(ErrorCode::truncated);
  }
  pixels = true;
  out.resize(int(full_w), int(full_h));
  const bool placed =
      data.min.x != full.min.x || data.min.y != full.min.y || data_w != full_w || data_h != full_h;
  if (placed) std::fill(out.rgb.begin(), out.rgb.end(), 0.0f);
  const HalfRowKernel convert = half_row_kernel(options.kernel.value_or(KernelIsa::scalar));
  ErrorCode reason = ErrorCode::format;
  if (choice.luminance_chroma) {
    const uint16_t* rgba = read_luminance_chroma(path, choice.layer, s);
    place_rows(s, s.y, s.height, rgba, full.min.x, full.min.y, convert, out);
  } else if (!read_channels(file, path, choice.part, names, all_half, s, full,
                            options.kernel.value_or(KernelIsa::scalar), options.openexr_decoders,
                            out, error, reason)) {
    return status_of(reason);
  }

  info = FloatFrameInfo{};
  info.layer = choice.layer;
  info.channels = list_of(names);
  info.pixel_type = type_name(header.channels().findChannel(names[0])->type);
  info.compression = compression_name(header.compression());
  info.part = choice.part;
  info.parts = parts;
  info.data_window_placed = placed;
  info.pixel_aspect = header.pixelAspectRatio();
  if (Imf::hasChromaticities(header)) {
    const Imf::Chromaticities& c = Imf::chromaticities(header);
    const Chromaticities chroma = {c.red.x,  c.red.y,  c.green.x, c.green.y,
                                   c.blue.x, c.blue.y, c.white.x, c.white.y};
    if (!convert_to_rec709(chroma, path, out, info.primaries_converted, error))
      return status_of(ErrorCode::format);
  }
  return 0;
}

}  // namespace

int read_exr_frame(const std::string& path, const FloatReadOptions& options, FloatImage& out,
                   FloatFrameInfo& info, std::string& error) {
  set_up_openexr();
  if (const std::string why = walk_exr_file_headers(path); !why.empty()) {
    error = fmt::format("{}: {}", path, why);
    return status_of(ErrorCode::format);
  }
  bool pixels = false;
  try {
    return read(path, options, out, info, error, pixels);
  } catch (const std::exception& e) {
    error = fmt::format("{}: {}", path, one_line(e.what()));
    // OpenEXR says "Early end of file" or "Unexpected end of file" for a short file.
    if (std::string_view(e.what()).find("end of file") != std::string_view::npos)
      return status_of(ErrorCode::truncated);
  } catch (...) {
    error = fmt::format("{}: unreadable OpenEXR file", path);
  }
  return status_of(pixels ? ErrorCode::corrupt : ErrorCode::format);
}

}  // namespace hdrcast
