// Which channels of a multi-part, multi-layer file a frame is read from: the layer asked for,
// else the unnamed R, G, B (or Y), else a renderer's beauty layer, else the first with colour.
#pragma once

#include <string>
#include <vector>

namespace hdrcast {

// The channels a frame is read from: three of one layer, or one (Y) shown as grey, or Y with
// the chroma pair RY, BY of a luminance/chroma file.
struct ChannelChoice {
  int part = -1;  // -1: no colour channels anywhere
  std::string layer;
  int index[3] = {-1, -1, -1};  // R, G, B (all three Y for grey and luminance/chroma)
  bool grey = false;
  bool luminance_chroma = false;  // Y, RY and BY: OpenEXR's RGBA-to-YCA encoding
};

// The layers of a part's channel names: every prefix before a final ".R", ".G", ".B" or ".Y".
std::vector<std::string> layers_of(const std::vector<std::string>& names);

// The choice for one file, given each part's channel names. `layers` gets every layer named
// in any part, in order of first appearance.
ChannelChoice choose_channels(const std::vector<std::vector<std::string>>& part_channels,
                              const std::string& layer, std::vector<std::string>& layers);

// The names of the channels `choice` reads, e.g. {"R", "G", "B"}, {"Y"} or {"Y", "RY", "BY"}.
std::vector<std::string> chosen_names(const ChannelChoice& choice,
                                      const std::vector<std::string>& names);

// "a, b, c".
std::string list_of(const std::vector<std::string>& names);

// The error for `path` when no channels could be chosen: none with colour in its `parts`
// parts, or (a `layer` was asked for) no such layer, with the `layers` there are.
std::string no_colour_message(const std::string& path, const std::string& layer, int parts,
                              const std::vector<std::string>& layers);

}  // namespace hdrcast
