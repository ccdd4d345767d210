// Locates and reads the blender-data HDRIs for the benchmarks.
#include "bench_stages/pictures.h"

#include <fmt/format.h>

#include <cstdlib>
#include <filesystem>

#include "generate/fit_picture.h"
#include "generate/procedural_sky.h"
#include "image_io/float_image_io.h"

namespace hdrcast {
namespace {

const char* const kPictures[] = {"city", "forest", "night"};
constexpr const char* kFolder = "third_party_data/blender-studiolights";

bool holds_pictures(const std::filesystem::path& dir) {
  std::error_code ec;
  return std::filesystem::exists(dir / "forest.exr", ec);
}

}  // namespace

std::string find_pictures_dir(const std::string& dir) {
  if (!dir.empty()) return dir;
  if (const char* env = std::getenv("HDRCAST_PICTURES"); env && *env) return env;
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  for (const std::filesystem::path& root :
       {std::filesystem::current_path(ec), exe.parent_path().parent_path()})
    if (holds_pictures(root / kFolder)) return (root / kFolder).string();
  return {};
}

std::vector<BenchPicture> read_bench_pictures(const std::string& dir) {
  std::vector<BenchPicture> out;
  if (dir.empty()) return out;
  for (const char* name : kPictures) {
    BenchPicture p;
    p.name = name;
    const std::string path = (std::filesystem::path(dir) / (p.name + ".exr")).string();
    if (auto r = read_float_image(path, p.image); !r) {
      fmt::print(stderr, "hdrcast bench: {} left out: {}\n", name, r.error().message);
      continue;
    }
    out.push_back(std::move(p));
  }
  return out;
}

std::vector<BenchInput> bench_inputs_at(int width, int height,
                                        const std::vector<BenchPicture>& pictures) {
  std::vector<BenchInput> in;
  BenchInput sky{"sky", {}};
  SkyParams p;
  p.sun_elevation_deg = 30;
  p.sun_radius_deg = 1.0;
  render_sky(p, width, height, sky.base);
  in.push_back(std::move(sky));
  for (const BenchPicture& pic : pictures) {
    BenchInput real{pic.name, {}};
    fit_picture(pic.image, width, height, real.base);
    in.push_back(std::move(real));
  }
  return in;
}

}  // namespace hdrcast
