// The sample sequences `hdrcast generate` writes: each renders frame i of n and sets its scene.
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

#include "base/image.h"
#include "scene/scene.h"

namespace hdrcast {

struct GeneratorRequest {
  int width = 0;  // 0: the generator's default
  int height = 0;
  int frames = 0;
  double fps = 0;
  uint64_t seed = 1;
  double stops = 0;  // how far an exposure sweep goes either way (sweep); 0: the generator's own
  const FloatImage* source = nullptr;  // --from: real content to build on, where the generator can
};

struct SequenceGenerator {
  std::string_view name;
  std::string_view summary;
  int width, height, frames;
  double fps;
  bool uses_source;  // takes --from
  // Renders frame `index` of `request.frames` (request already resolved: no zeros).
  void (*render)(const GeneratorRequest& request, int index, RgbeImage& out);
  // The scene settings this sequence is meant to be played with (frames and name aside).
  void (*configure)(const GeneratorRequest& request, Scene& scene);
};

const std::vector<SequenceGenerator>& sequence_generators();
const SequenceGenerator* find_sequence_generator(std::string_view name);
// Fills the request's zeros from the generator's defaults.
GeneratorRequest resolve_request(const SequenceGenerator& g, GeneratorRequest request);

// One definition per file, generate_<name>.cpp.
SequenceGenerator sky_day_generator();
SequenceGenerator tunnel_exit_generator();
SequenceGenerator strobe_generator();
SequenceGenerator night_city_generator();
SequenceGenerator cuts_generator();
SequenceGenerator extremes_generator();
SequenceGenerator orbit_generator();
SequenceGenerator sweep_generator();

}  // namespace hdrcast
