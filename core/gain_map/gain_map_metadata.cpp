// Gain map metadata: XMP text by hand (a fixed shape, numbers with enough digits to read back
// within 1e-6) and the ISO 21496-1 block, big-endian, as the standard lays it out.
#include "gain_map/gain_map_metadata.h"

#include <fmt/format.h>

#include <cmath>

#include "gain_map/big_endian.h"

namespace hdrcast {
namespace {

constexpr uint32_t kDenominator = 1u << 20;
constexpr uint8_t kMultiChannel = 1u << 7, kBaseColourSpace = 1u << 6, kCommonDenominator = 1u << 3;

using big_endian::put_u16;
using big_endian::put_u32;

uint32_t unsigned_n(double v) {
  return uint32_t(std::lround(v * kDenominator));
}

uint32_t signed_n(double v) {  // two's complement of the rounded numerator
  return uint32_t(int32_t(std::lround(v * kDenominator)));
}

// A number as XMP carries it: enough digits that reading it back is within 1e-6.
std::string number(double v) {
  return fmt::format("{:.7g}", v);
}

// In the xpacket wrapper the XMP specification (part 1, 7.3) puts around a packet in a file.
const char* const kXmpHead =
    "<?xpacket begin=\"\xEF\xBB\xBF\" id=\"W5M0MpCehiHzreSzNTczkc9d\"?>\n"
    "<x:xmpmeta xmlns:x=\"adobe:ns:meta/\" x:xmptk=\"hdrcast\">\n"
    " <rdf:RDF xmlns:rdf=\"http://www.w3.org/1999/02/22-rdf-syntax-ns#\">\n";
const char* const kXmpTail = " </rdf:RDF>\n</x:xmpmeta>\n<?xpacket end=\"w\"?>";

// Reads the block big-endian, refusing to go past its end.
class BlockReader {
 public:
  explicit BlockReader(std::span<const uint8_t> b) : b_(b) {}
  bool u8(uint8_t& v) {
    if (at_ + 1 > b_.size()) return false;
    v = b_[at_++];
    return true;
  }
  bool u16(uint16_t& v) {
    if (at_ + 2 > b_.size()) return false;
    v = big_endian::read_u16(b_, at_);
    at_ += 2;
    return true;
  }
  bool u32(uint32_t& v) {
    if (at_ + 4 > b_.size()) return false;
    v = big_endian::read_u32(b_, at_);
    at_ += 4;
    return true;
  }
  size_t at() const { return at_; }

 private:
  std::span<const uint8_t> b_;
  size_t at_ = 0;
};

}  // namespace

Result<void> check_gain_map_metadata(const GainMapMetadata& m) {
  auto bad = [](const char* what) {
    return Error{ErrorCode::usage, fmt::format("gain map metadata: {}", what)};
  };
  for (double v : {m.min_log2, m.max_log2, m.gamma, m.offset_sdr, m.offset_hdr, m.capacity_min_log2,
                   m.capacity_max_log2})
    if (!std::isfinite(v)) return bad("a value is not finite");
  if (std::fabs(m.min_log2) > 100 || std::fabs(m.max_log2) > 100)
    return bad("GainMapMin and GainMapMax must lie within 100 stops");
  if (m.max_log2 <= m.min_log2) return bad("GainMapMax must be above GainMapMin");
  if (m.gamma <= 0 || m.gamma > 100) return bad("Gamma must be above 0 and at most 100");
  if (std::fabs(m.offset_sdr) > 1 || std::fabs(m.offset_hdr) > 1)
    return bad("OffsetSDR and OffsetHDR must lie within -1 and 1");
  if (m.capacity_min_log2 < 0 || m.capacity_max_log2 > 100 ||
      m.capacity_max_log2 <= m.capacity_min_log2)
    return bad("HDRCapacityMin must be at least 0 and below HDRCapacityMax, at most 100");
  return {};
}

std::string primary_image_xmp(size_t gain_map_length) {
  return fmt::format(
      "{}  <rdf:Description rdf:about=\"\"\n"
      "    xmlns:Container=\"http://ns.google.com/photos/1.0/container/\"\n"
      "    xmlns:Item=\"http://ns.google.com/photos/1.0/container/item/\"\n"
      "    xmlns:hdrgm=\"http://ns.adobe.com/hdr-gain-map/1.0/\"\n"
      "    hdrgm:Version=\"1.0\">\n"
      "   <Container:Directory>\n"
      "    <rdf:Seq>\n"
      "     <rdf:li rdf:parseType=\"Resource\">\n"
      "      <Container:Item Item:Semantic=\"Primary\" Item:Mime=\"image/jpeg\"/>\n"
      "     </rdf:li>\n"
      "     <rdf:li rdf:parseType=\"Resource\">\n"
      "      <Container:Item Item:Semantic=\"GainMap\" Item:Mime=\"image/jpeg\" "
      "Item:Length=\"{}\"/>\n"
      "     </rdf:li>\n"
      "    </rdf:Seq>\n"
      "   </Container:Directory>\n"
      "  </rdf:Description>\n{}",
      kXmpHead, gain_map_length, kXmpTail);
}

std::string gain_map_xmp(const GainMapMetadata& m) {
  return fmt::format(
      "{}  <rdf:Description rdf:about=\"\"\n"
      "    xmlns:hdrgm=\"http://ns.adobe.com/hdr-gain-map/1.0/\"\n"
      "    hdrgm:Version=\"1.0\"\n"
      "    hdrgm:GainMapMin=\"{}\"\n"
      "    hdrgm:GainMapMax=\"{}\"\n"
      "    hdrgm:Gamma=\"{}\"\n"
      "    hdrgm:OffsetSDR=\"{}\"\n"
      "    hdrgm:OffsetHDR=\"{}\"\n"
      "    hdrgm:HDRCapacityMin=\"{}\"\n"
      "    hdrgm:HDRCapacityMax=\"{}\"\n"
      "    hdrgm:BaseRenditionIsHDR=\"False\"/>\n{}",
      kXmpHead, number(m.min_log2), number(m.max_log2), number(m.gamma), number(m.offset_sdr),
      number(m.offset_hdr), number(m.capacity_min_log2), number(m.capacity_max_log2), kXmpTail);
}

std::vector<uint8_t> iso_version_block() {
  std::vector<uint8_t> out;
  put_u16(out, 0);  // minimum_version
  put_u16(out, 0);  // writer_version
  return out;
}

std::vector<uint8_t> iso_gain_map_block(const GainMapMetadata& m) {
  std::vector<uint8_t> out = iso_version_block();
  out.push_back(kBaseColourSpace | kCommonDenominator);  // one channel, forward direction
  put_u32(out, kDenominator);
  put_u32(out, unsigned_n(m.capacity_min_log2));  // base_hdr_headroom
  put_u32(out, unsigned_n(m.capacity_max_log2));  // alternate_hdr_headroom
  put_u32(out, signed_n(m.min_log2));
  put_u32(out, signed_n(m.max_log2));
  put_u32(out, unsigned_n(m.gamma));
  put_u32(out, signed_n(m.offset_sdr));  // base_offset
  put_u32(out, signed_n(m.offset_hdr));  // alternate_offset
  return out;
}

Result<GainMapMetadata> parse_iso_gain_map_block(std::span<const uint8_t> block) {
  BlockReader r(block);
  auto fail = [&r](const std::string& what) {
    return Error{ErrorCode::corrupt,
                 fmt::format("ISO 21496-1 gain map block, byte {}: {}", r.at(), what)};
  };
  uint16_t min_version = 0, writer_version = 0;
  uint8_t flags = 0;
  if (!r.u16(min_version) || !r.u16(writer_version)) return fail("ends before its versions");
  if (min_version != 0) return fail(fmt::format("minimum version {}, not 0", min_version));
  if (!r.u8(flags)) return fail("ends before its flags");
  if (flags & 4) return fail("the base image is the HDR one (backward direction)");
  const int channels = (flags & kMultiChannel) ? 3 : 1;
  const bool common = (flags & kCommonDenominator) != 0;
  uint32_t denominator = 1;
  if (common && !r.u32(denominator)) return fail("ends before the common denominator");
  // A fraction: numerator, then its own denominator unless the common one is used.
  auto fraction = [&](bool is_signed, double& value) -> bool {
    uint32_t n = 0, d = denominator;
    if (!r.u32(n) || (!common && !r.u32(d)) || d == 0) return false;
    value = is_signed ? double(int32_t(n)) / d : double(n) / d;
    return true;
  };
  GainMapMetadata m;
  if (!fraction(false, m.capacity_min_log2) || !fraction(false, m.capacity_max_log2))
    return fail("the headrooms are cut short or have a denominator of 0");
  for (int c = 0; c < channels; ++c) {
    GainMapMetadata channel;
    if (!fraction(true, channel.min_log2) || !fraction(true, channel.max_log2) ||
        !fraction(false, channel.gamma) || !fraction(true, channel.offset_sdr) ||
        !fraction(true, channel.offset_hdr))
      return fail(fmt::format("channel {} is cut short or has a denominator of 0", c));
    if (c == 0) {
      m.min_log2 = channel.min_log2;
      m.max_log2 = channel.max_log2;
      m.gamma = channel.gamma;
      m.offset_sdr = channel.offset_sdr;
      m.offset_hdr = channel.offset_hdr;
    }
  }
  return m;
}

}  // namespace hdrcast
