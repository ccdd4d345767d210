// The list of sample-sequence generators.
#include "generate/sequence_generator.h"

namespace hdrcast {

const std::vector<SequenceGenerator>& sequence_generators() {
  static const std::vector<SequenceGenerator> all = {
      sky_day_generator(), tunnel_exit_generator(), strobe_generator(), night_city_generator(),
      cuts_generator(),    extremes_generator(),    orbit_generator(),  sweep_generator()};
  return all;
}

const SequenceGenerator* find_sequence_generator(std::string_view name) {
  for (const auto& g : sequence_generators())
    if (g.name == name) return &g;
  return nullptr;
}

GeneratorRequest resolve_request(const SequenceGenerator& g, GeneratorRequest r) {
  if (r.width <= 0 || r.height <= 0) {
    r.width = g.width;
    r.height = g.height;
  }
  if (r.frames <= 0) r.frames = g.frames;
  if (r.fps <= 0) r.fps = g.fps;
  return r;
}

}  // namespace hdrcast
