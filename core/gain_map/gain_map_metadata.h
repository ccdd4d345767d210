// The metadata of a gain map (Adobe's gain map specification, ISO 21496-1): how the gain map's
// 8-bit values turn into a per-pixel boost of the SDR picture, and for which display headroom
// the whole boost applies. Written twice, as the hdrgm XMP fields and as the ISO 21496-1
// binary block, and read back from the binary block (the tests, and anyone checking a file).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "base/error.h"

namespace hdrcast {

// Every log2 value in stops. With BaseRenditionIsHDR false: the base image is the SDR one.
struct GainMapMetadata {
  double min_log2 = 0;           // GainMapMin: the boost a gain map value of 0 means
  double max_log2 = 1;           // GainMapMax: the boost a value of 255 means
  double gamma = 1;              // the values are ((log2 boost - min) / (max - min))^gamma
  double offset_sdr = 1.0 / 64;  // added to SDR and HDR linear values before the ratio
  double offset_hdr = 1.0 / 64;
  double capacity_min_log2 = 0;  // HDRCapacityMin: below this display headroom, no boost
  double capacity_max_log2 = 1;  // HDRCapacityMax: from this headroom on, the whole boost
};

// An error naming the field when a value cannot be written (not finite, max <= min, gamma <= 0,
// capacities out of order, beyond +-100 stops or offsets beyond +-1).
Result<void> check_gain_map_metadata(const GainMapMetadata& m);

// The XMP packet of the primary image: hdrgm:Version and the container directory, the gain
// map's item carrying its length in bytes as it stands in the file.
std::string primary_image_xmp(size_t gain_map_length);
// The XMP packet of the gain map image: every hdrgm field.
std::string gain_map_xmp(const GainMapMetadata& m);

// The ISO 21496-1 block of the gain map image (after its "urn:iso:std:iso:ts:21496:-1\0"
// name): versions 0, one channel, the base colour space, one common denominator (2^20, so
// 1/64 and every value written here to six digits are exact or within 1e-6).
std::vector<uint8_t> iso_gain_map_block(const GainMapMetadata& m);
// The primary image's ISO 21496-1 block: the versions alone (0 and 0).
std::vector<uint8_t> iso_version_block();
// The binary block back (either denominator form, one or three channels, the first taken).
Result<GainMapMetadata> parse_iso_gain_map_block(std::span<const uint8_t> block);

}  // namespace hdrcast
