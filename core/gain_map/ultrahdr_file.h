// Ultra HDR files: an ordinary JPEG (the SDR picture every decoder shows) followed by a second
// JPEG, the gain map, tied together by a Multi-Picture Format index (CIPA DC-007) in the first
// and described by XMP (Adobe's hdrgm fields, Google's container directory) and ISO 21496-1
// blocks, laid out as libultrahdr writes them, which Chrome, Android and Safari read.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "base/error.h"
#include "gain_map/gain_map_metadata.h"

namespace hdrcast {

// The file of `primary` (the SDR JPEG) and `gain_map` (a JPEG, grey or colour), each as the
// encoder made it (starting with SOI); an error when either is no JPEG or the metadata cannot
// be written (check_gain_map_metadata).
Result<std::vector<uint8_t>> assemble_ultrahdr(std::span<const uint8_t> primary,
                                               std::span<const uint8_t> gain_map,
                                               const GainMapMetadata& metadata);
// The same into `out` (cleared first), for a caller that reuses its buffer frame after frame.
Result<void> assemble_ultrahdr(std::span<const uint8_t> primary, std::span<const uint8_t> gain_map,
                               const GainMapMetadata& metadata, std::vector<uint8_t>& out);

// What a reader finds: both images (views into the file) as the MPF index places them, the
// metadata of the gain map's ISO 21496-1 block, and the XMP packets of both.
struct UltraHdrParts {
  std::span<const uint8_t> primary, gain_map;
  size_t gain_map_offset = 0;  // where the gain map starts in the file
  GainMapMetadata metadata;
  std::string primary_xmp, gain_map_xmp;
};
// An error naming the byte and what was expected when the file is not one.
Result<UltraHdrParts> split_ultrahdr(std::span<const uint8_t> file);

}  // namespace hdrcast
