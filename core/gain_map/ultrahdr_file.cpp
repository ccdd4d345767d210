// Ultra HDR files: the primary image gets an APP1 XMP, an APP2 ISO version block and an APP2 MPF
// index after its SOI (and its JFIF APP0, which JFIF puts right after the SOI); the gain map an
// APP1 XMP and an APP2 ISO metadata block. The reader walks the marker segments before the first
// scan of each image.
#include "gain_map/ultrahdr_file.h"

#include <fmt/format.h>

#include <cstring>
#include <optional>

#include "gain_map/big_endian.h"

namespace hdrcast {
namespace {

constexpr char kXmpName[] = "http://ns.adobe.com/xap/1.0/";  // + NUL, as APP1 names it
constexpr char kIsoName[] = "urn:iso:std:iso:ts:21496:-1";   // + NUL
constexpr char kMpfName[] = "MPF";                           // + NUL
constexpr uint8_t kApp1 = 0xE1, kApp2 = 0xE2, kSos = 0xDA, kEoi = 0xD9, kSoi = 0xD8;
// MPF: the TIFF header, the IFD of three entries and no next IFD, then two 16-byte entries.
constexpr size_t kMpfEntries = 2;
constexpr size_t kMpfTiffSize = 4 + 4 + 2 + 3 * 12 + 4 + kMpfEntries * 16;
constexpr uint32_t kMpPrimary = 0x030000;  // MP entry attribute: baseline primary image

bool is_jpeg(std::span<const uint8_t> b) {
  return b.size() >= 4 && b[0] == 0xFF && b[1] == kSoi;
}

// Where a JPEG's own segments go on after its SOI and its JFIF APP0 (if it opens with one):
// the segments added here follow those, as JFIF asks.
size_t after_app0(std::span<const uint8_t> jpeg) {
  constexpr uint8_t kApp0 = 0xE0;
  if (jpeg.size() < 6 || jpeg[2] != 0xFF || jpeg[3] != kApp0) return 2;
  const size_t end = 4 + ((size_t(jpeg[4]) << 8) | jpeg[5]);
  return end <= jpeg.size() ? end : 2;
}

using big_endian::put_u16;
using big_endian::put_u32;
using big_endian::read_u16;
using big_endian::read_u32;

// One marker segment: FF marker, its length, the name (with its NUL) and the payload.
Result<void> put_segment(std::vector<uint8_t>& out, uint8_t marker, const char* name,
                         std::span<const uint8_t> payload) {
  const size_t length = 2 + std::strlen(name) + 1 + payload.size();
  if (length > 0xFFFF)
    return Error{
        ErrorCode::limit,
        fmt::format("Ultra HDR: a {} segment of {} bytes does not fit in one", name, length)};
  out.push_back(0xFF);
  out.push_back(marker);
  put_u16(out, uint32_t(length));
  out.insert(out.end(), name, name + std::strlen(name) + 1);
  out.insert(out.end(), payload.begin(), payload.end());
  return {};
}

std::span<const uint8_t> bytes_of(const std::string& s) {
  return {reinterpret_cast<const uint8_t*>(s.data()), s.size()};
}

// The MPF payload after its name: big-endian TIFF header, version, count, entries.
std::vector<uint8_t> mpf_payload(uint32_t primary_size, uint32_t gain_map_size,
                                 uint32_t gain_map_offset) {
  std::vector<uint8_t> t = {'M', 'M', 0x00, 0x2A};
  t.reserve(kMpfTiffSize);
  put_u32(t, 8);  // the IFD right after this header
  put_u16(t, 3);
  put_u16(t, 0xB000);  // MPFVersion, UNDEFINED x 4: "0100"
  put_u16(t, 7);
  put_u32(t, 4);
  t.insert(t.end(), {'0', '1', '0', '0'});
  put_u16(t, 0xB001);  // NumberOfImages, LONG x 1
  put_u16(t, 4);
  put_u32(t, 1);
  put_u32(t, uint32_t(kMpfEntries));
  put_u16(t, 0xB002);  // MPEntry, UNDEFINED x 32, at the offset that follows the IFD
  put_u16(t, 7);
  put_u32(t, uint32_t(kMpfEntries * 16));
  put_u32(t, 4 + 4 + 2 + 3 * 12 + 4);
  put_u32(t, 0);  // no next IFD
  put_u32(t, kMpPrimary);
  put_u32(t, primary_size);
  put_u32(t, 0);  // the primary image's offset is 0 by definition
  put_u32(t, 0);  // no dependent images
  put_u32(t, 0);  // the gain map: a plain JPEG
  put_u32(t, gain_map_size);
  put_u32(t, gain_map_offset);  // from the TIFF header's first byte
  put_u32(t, 0);
  return t;
}

struct Segment {
  uint8_t marker = 0;
  size_t at = 0;                  // of its FF
  std::span<const uint8_t> body;  // after the length
};

// The marker segments of the image at `image` in `file`, up to its first scan.
Result<std::vector<Segment>> segments_of(std::span<const uint8_t> file, size_t image,
                                         const char* which) {
  auto fail = [&](size_t at, const std::string& what) {
    return Error{ErrorCode::corrupt, fmt::format("Ultra HDR {}, byte {}: {}", which, at, what)};
  };
  if (image + 2 > file.size() || file[image] != 0xFF || file[image + 1] != kSoi)
    return fail(image, "expected a JPEG's start of image (FF D8)");
  std::vector<Segment> out;
  size_t at = image + 2;
  while (true) {
    if (at + 4 > file.size()) return fail(at, "the file ends inside the image's headers");
    if (file[at] != 0xFF) return fail(at, "expected a marker (FF)");
    const uint8_t marker = file[at + 1];
    if (marker == 0xFF) {  // a fill byte
      ++at;
      continue;
    }
    if (marker == kSos || marker == kEoi) return out;
    const size_t length = read_u16(file, at + 2);
    if (length < 2 || at + 2 + length > file.size())
      return fail(at, fmt::format("a segment of {} bytes passes the end of the file", length));
    out.push_back({marker, at, file.subspan(at + 4, length - 2)});
    at += 2 + length;
  }
}

// The payload of the first segment of `marker` named `name` (with its NUL), if there is one.
std::optional<Segment> named(const std::vector<Segment>& segments, uint8_t marker,
                             const char* name) {
  const size_t n = std::strlen(name) + 1;
  for (const Segment& s : segments)
    if (s.marker == marker && s.body.size() >= n && std::memcmp(s.body.data(), name, n) == 0)
      return Segment{s.marker, s.at, s.body.subspan(n)};
  return std::nullopt;
}

}  // namespace

Result<void> assemble_ultrahdr(std::span<const uint8_t> primary, std::span<const uint8_t> gain_map,
                               const GainMapMetadata& metadata, std::vector<uint8_t>& out) {
  if (!is_jpeg(primary)) return Error{ErrorCode::usage, "Ultra HDR: the primary image is no JPEG"};
  if (!is_jpeg(gain_map)) return Error{ErrorCode::usage, "Ultra HDR: the gain map is no JPEG"};
  if (auto ok = check_gain_map_metadata(metadata); !ok) return ok;
  // The gain map image first: its length goes into the primary image's XMP.
  const size_t map_own = after_app0(gain_map), primary_own = after_app0(primary);
  std::vector<uint8_t> map_head(gain_map.begin(), gain_map.begin() + ptrdiff_t(map_own));
  if (auto r = put_segment(map_head, kApp1, kXmpName, bytes_of(gain_map_xmp(metadata))); !r)
    return r;
  if (auto r = put_segment(map_head, kApp2, kIsoName, iso_gain_map_block(metadata)); !r) return r;
  const size_t map_size = map_head.size() + gain_map.size() - map_own;

  out.clear();
  out.reserve(primary.size() + map_size + 2048);
  out.insert(out.end(), primary.begin(), primary.begin() + ptrdiff_t(primary_own));
  if (auto r = put_segment(out, kApp1, kXmpName, bytes_of(primary_image_xmp(map_size))); !r)
    return r;
  if (auto r = put_segment(out, kApp2, kIsoName, iso_version_block()); !r) return r;
  const size_t mpf_segment = 4 + sizeof kMpfName + kMpfTiffSize;
  const size_t tiff_at = out.size() + 4 + sizeof kMpfName;
  const size_t primary_size = out.size() + mpf_segment + primary.size() - primary_own;
  if (primary_size + map_size > 0xFFFFFFFFu)
    return Error{ErrorCode::limit, "Ultra HDR: the images pass the 4 GiB MPF can index"};
  if (auto r = put_segment(out, kApp2, kMpfName,
                           mpf_payload(uint32_t(primary_size), uint32_t(map_size),
                                       uint32_t(primary_size - tiff_at)));
      !r)
    return r;
  out.insert(out.end(), primary.begin() + ptrdiff_t(primary_own), primary.end());
  out.insert(out.end(), map_head.begin(), map_head.end());
  out.insert(out.end(), gain_map.begin() + ptrdiff_t(map_own), gain_map.end());
  return {};
}

Result<std::vector<uint8_t>> assemble_ultrahdr(std::span<const uint8_t> primary,
                                               std::span<const uint8_t> gain_map,
                                               const GainMapMetadata& metadata) {
  std::vector<uint8_t> out;
  if (auto r = assemble_ultrahdr(primary, gain_map, metadata, out); !r) return r.error();
  return out;
}

Result<UltraHdrParts> split_ultrahdr(std::span<const uint8_t> file) {
  auto head = segments_of(file, 0, "primary image");
  if (!head) return head.error();
  const auto mpf = named(*head, kApp2, kMpfName);
  if (!mpf) return Error{ErrorCode::format, "Ultra HDR: the primary image has no MPF index"};
  const std::span<const uint8_t> t = mpf->body;
  const size_t tiff_at = mpf->at + 4 + sizeof kMpfName;
  auto fail = [&](size_t at, const std::string& what) {
    return Error{ErrorCode::corrupt,
                 fmt::format("Ultra HDR MPF index, byte {}: {}", tiff_at + at, what)};
  };
  if (t.size() < 8) return fail(0, "shorter than a TIFF header");
  const bool big = t[0] == 'M' && t[1] == 'M';
  if (!big && !(t[0] == 'I' && t[1] == 'I')) return fail(0, "expected MM or II");
  const size_t ifd = read_u32(t, 4, big);
  if (ifd + 2 > t.size()) return fail(4, "the IFD lies past the segment");
  const size_t count = read_u16(t, ifd, big);
  if (ifd + 2 + count * 12 > t.size()) return fail(ifd, "the IFD's entries pass the segment");
  size_t entries_at = 0, entries_size = 0;
  for (size_t i = 0; i < count; ++i) {
    const size_t e = ifd + 2 + i * 12;
    if (read_u16(t, e, big) == 0xB002) {
      entries_size = read_u32(t, e + 4, big);
      entries_at = read_u32(t, e + 8, big);
    }
  }
  if (entries_size < 32 || entries_at + entries_size > t.size())
    return fail(ifd, "no MP entries for two images within the segment");
  const size_t primary_size = read_u32(t, entries_at + 4, big);
  const size_t map_size = read_u32(t, entries_at + 16 + 4, big);
  const size_t map_at = tiff_at + read_u32(t, entries_at + 16 + 8, big);
  if (primary_size > file.size() || map_at < primary_size || map_size > file.size() ||
      map_at > file.size() - map_size)
    return fail(entries_at, fmt::format("the images ({} bytes, then {} at {}) do not lie within "
                                        "the file's {} bytes",
                                        primary_size, map_size, map_at, file.size()));
  UltraHdrParts parts;
  parts.primary = file.subspan(0, primary_size);
  parts.gain_map = file.subspan(map_at, map_size);
  parts.gain_map_offset = map_at;
  auto map_head = segments_of(file.subspan(0, map_at + map_size), map_at, "gain map");
  if (!map_head) return map_head.error();
  const auto iso = named(*map_head, kApp2, kIsoName);
  if (!iso) return Error{ErrorCode::format, "Ultra HDR: the gain map has no ISO 21496-1 block"};
  auto metadata = parse_iso_gain_map_block(iso->body);
  if (!metadata) return metadata.error();
  parts.metadata = *metadata;
  for (auto [segments, xmp] :
       {std::pair{&*head, &parts.primary_xmp}, std::pair{&*map_head, &parts.gain_map_xmp}})
    if (const auto x = named(*segments, kApp1, kXmpName))
      xmp->assign(reinterpret_cast<const char*>(x->body.data()), x->body.size());
  return parts;
}

}  // namespace hdrcast
