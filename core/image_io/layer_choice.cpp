// The layer a frame is read from, by the rules of layer_choice.h.
#include "image_io/layer_choice.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>

namespace hdrcast {
namespace {

// In one part's channel names, R, G and B (or Y) of `layer` ("" for the unnamed layer).
bool find_layer(const std::vector<std::string>& names, const std::string& layer, int part,
                ChannelChoice& out) {
  const std::string prefix = layer.empty() ? "" : layer + ".";
  auto index_of = [&](const char* c) {
    const auto it = std::find(names.begin(), names.end(), prefix + c);
    return it == names.end() ? -1 : int(it - names.begin());
  };
  const int r = index_of("R"), g = index_of("G"), b = index_of("B"), y = index_of("Y");
  if (r >= 0 && g >= 0 && b >= 0) {
    out = ChannelChoice{part, layer, {r, g, b}, false, false};
    return true;
  }
  if (y >= 0) {
    const bool chroma = index_of("RY") >= 0 && index_of("BY") >= 0;
    out = ChannelChoice{part, layer, {y, y, y}, !chroma, chroma};
    return true;
  }
  return false;
}

// The layer a renderer writes its final picture to: Blender's Combined pass, "beauty", "rgba".
bool is_beauty_layer(const std::string& layer) {
  const size_t dot = layer.rfind('.');
  std::string last = dot == std::string::npos ? layer : layer.substr(dot + 1);
  std::transform(last.begin(), last.end(), last.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  return last == "combined" || last == "beauty" || last == "rgba";
}

}  // namespace

std::vector<std::string> layers_of(const std::vector<std::string>& names) {
  std::vector<std::string> out;
  for (const std::string& n : names) {
    const size_t dot = n.rfind('.');
    if (dot == std::string::npos) continue;
    const std::string layer = n.substr(0, dot);
    if (std::find(out.begin(), out.end(), layer) == out.end()) out.push_back(layer);
  }
  return out;
}

ChannelChoice choose_channels(const std::vector<std::vector<std::string>>& part_channels,
                              const std::string& layer, std::vector<std::string>& layers) {
  ChannelChoice choice;
  const int parts = int(part_channels.size());
  for (int part = 0; part < parts; ++part) {
    for (const std::string& l : layers_of(part_channels[size_t(part)]))
      if (std::find(layers.begin(), layers.end(), l) == layers.end()) layers.push_back(l);
    if (choice.part < 0) find_layer(part_channels[size_t(part)], layer, part, choice);
  }
  for (const bool beauty_only : {true, false})
    for (int part = 0; choice.part < 0 && layer.empty() && part < parts; ++part)
      for (const std::string& l : layers_of(part_channels[size_t(part)]))
        if ((!beauty_only || is_beauty_layer(l)) &&
            find_layer(part_channels[size_t(part)], l, part, choice))
          break;
  return choice;
}

std::vector<std::string> chosen_names(const ChannelChoice& choice,
                                      const std::vector<std::string>& names) {
  const std::string& y = names[size_t(choice.index[0])];
  if (choice.luminance_chroma) {
    const std::string prefix = y.substr(0, y.size() - 1);  // "layer." or ""
    return {y, prefix + "RY", prefix + "BY"};
  }
  if (choice.grey) return {y};
  return {y, names[size_t(choice.index[1])], names[size_t(choice.index[2])]};
}

std::string list_of(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

std::string no_colour_message(const std::string& path, const std::string& layer, int parts,
                              const std::vector<std::string>& layers) {
  if (layer.empty())
    return fmt::format("{}: no colour channels (R, G, B or Y) in any of its {} part(s)", path,
                       parts);
  return fmt::format("{}: no layer '{}' with R, G, B or Y (layers: {})", path, layer,
                     layers.empty() ? "none" : list_of(layers));
}

}  // namespace hdrcast
