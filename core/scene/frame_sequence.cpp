// Frame listing: pattern matching by scanning the folder once, never probing numbers one by one.
#include "scene/frame_sequence.h"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <optional>

#include "scene/frame_format.h"

namespace hdrcast {
namespace {

struct Pattern {
  std::string prefix, suffix;
  int width = 0;  // digits of %0Nd; 0 for %d
};

// Only one %d or %0Nd conversion, in the file name part.
std::optional<Pattern> parse_pattern(const std::string& name) {
  const size_t pct = name.find('%');
  if (pct == std::string::npos || name.find('%', pct + 1) != std::string::npos) return std::nullopt;
  size_t i = pct + 1;
  Pattern p;
  if (i < name.size() && name[i] == '0') {
    ++i;
    while (i < name.size() && std::isdigit(static_cast<unsigned char>(name[i])))
      p.width = p.width * 10 + (name[i++] - '0');
    if (p.width < 1 || p.width > 9) return std::nullopt;
  }
  if (i >= name.size() || name[i] != 'd') return std::nullopt;
  p.prefix = name.substr(0, pct);
  p.suffix = name.substr(i + 1);
  return p;
}

std::string format_number(const Pattern& p, int n) {
  std::string digits = std::to_string(n);
  if (int(digits.size()) < p.width) digits.insert(0, size_t(p.width) - digits.size(), '0');
  return p.prefix + digits + p.suffix;
}

std::filesystem::path frames_spec(const Scene& scene) {
  namespace fs = std::filesystem;
  return scene.base_dir.empty() || fs::path(scene.frames).is_absolute()
             ? fs::path(scene.frames)
             : fs::path(scene.base_dir) / scene.frames;
}

// The frame number `f` stands for under the pattern, if it matches.
std::optional<int> pattern_number(const Pattern& pattern, const std::string& f) {
  if (f.size() <= pattern.prefix.size() + pattern.suffix.size() ||
      f.compare(0, pattern.prefix.size(), pattern.prefix) != 0 ||
      f.compare(f.size() - pattern.suffix.size(), pattern.suffix.size(), pattern.suffix) != 0)
    return std::nullopt;
  const std::string digits =
      f.substr(pattern.prefix.size(), f.size() - pattern.prefix.size() - pattern.suffix.size());
  if (digits.empty() || digits.size() > 9 ||
      !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }))
    return std::nullopt;
  const int n = std::stoi(digits);
  if (format_number(pattern, n) != f) return std::nullopt;
  return n;
}

}  // namespace

std::string frames_folder(const Scene& scene) {
  namespace fs = std::filesystem;
  fs::path spec = frames_spec(scene);
  std::error_code ec;
  if (scene.frames.find('%') != std::string::npos || !fs::is_directory(spec, ec))
    spec = spec.parent_path();
  return spec.empty() ? std::string(".") : spec.string();
}

bool add_frame_file(const Scene& scene, const std::string& name, std::vector<FrameRef>& frames,
                    size_t max_frames) {
  namespace fs = std::filesystem;
  const fs::path spec = frames_spec(scene);
  const fs::path dir(frames_folder(scene));
  if (spec.filename().string().find('%') != std::string::npos) {
    auto pattern = parse_pattern(spec.filename().string());
    if (!pattern) return false;
    const auto n = pattern_number(*pattern, name);
    if (!n) return false;
    if (frames.empty()) {
      frames.push_back({*n, (dir / name).string()});
      return true;
    }
    auto at = std::lower_bound(frames.begin(), frames.end(), *n,
                               [](const FrameRef& f, int number) { return f.number < number; });
    // Listed (a missing frame of a gap is decoded now that it exists), or too many.
    if ((at != frames.end() && at->number == *n) || frames.size() >= max_frames) return false;
    if (at != frames.end()) {  // inside a jump of the numbering, or before the first
      frames.insert(at, {*n, (dir / name).string()});
      return true;
    }
    const int last = frames.back().number;
    const int from = *n - last - 1 <= kLongestListedGap ? last + 1 : *n;
    for (int k = from; k <= *n && frames.size() < max_frames; ++k)
      frames.push_back({k, (dir / format_number(*pattern, k)).string()});
    return true;
  }
  std::error_code ec;
  const auto format = frame_format_of(name);
  if (!fs::is_directory(spec, ec) || !format || frames.size() >= max_frames) return false;
  // One format per sequence: the first frame's.
  if (!frames.empty() && frame_format_of(frames.front().path) != format) return false;
  const std::string path = (dir / name).string();
  auto at = std::lower_bound(frames.begin(), frames.end(), path,
                             [](const FrameRef& f, const std::string& p) { return f.path < p; });
  if (at != frames.end() && at->path == path) return false;
  frames.insert(at, {0, path});
  for (size_t i = 0; i < frames.size(); ++i) frames[i].number = int(i);
  return true;
}

Result<std::vector<FrameRef>> resolve_frames(const Scene& scene, size_t max_frames) {
  namespace fs = std::filesystem;
  const fs::path spec = frames_spec(scene);
  std::error_code ec;
  std::vector<FrameRef> out;
  const std::string name = spec.filename().string();
  if (name.find('%') != std::string::npos) {
    if (!frame_format_of(name))
      return Error{ErrorCode::usage, fmt::format("{}: field 'frames': {}", scene.source,
                                                 not_a_frame_message(spec.string()))};
    auto pattern = parse_pattern(name);
    if (!pattern)
      return Error{ErrorCode::usage,
                   fmt::format("{}: field 'frames': '{}' must hold one %d or %0Nd", scene.source,
                               scene.frames)};
    const fs::path dir = spec.parent_path().empty() ? fs::path(".") : spec.parent_path();
    std::map<int, std::string> found;
    for (const auto& e : fs::directory_iterator(dir, ec))
      if (const auto n = pattern_number(*pattern, e.path().filename().string()))
        found[*n] = e.path().string();
    if (found.empty() && scene.follow && fs::is_directory(dir, ec)) return out;
    if (found.empty())
      return Error{ErrorCode::io,
                   fmt::format("{}: no frames match {}", scene.source, spec.string())};
    int previous = found.begin()->first - 1;
    for (const auto& [number, path] : found) {
      const int from = number - previous - 1 <= kLongestListedGap ? previous + 1 : number;
      for (int n = from; n <= number; ++n)
        out.push_back({n, (dir / format_number(*pattern, n)).string()});
      previous = number;
      if (out.size() > max_frames)
        return Error{ErrorCode::limit, fmt::format("{}: {} matches more than {} frames",
                                                   scene.source, spec.string(), max_frames)};
    }
    return out;
  }
  if (fs::is_directory(spec, ec)) {
    auto files = frame_files_of_folder(spec.string());
    if (!files) return Error{files.error().code, scene.source + ": " + files.error().message};
    for (size_t i = 0; i < files->size() && i < max_frames; ++i)
      out.push_back({int(i), (*files)[i]});
    if (out.empty() && !scene.follow)
      return Error{ErrorCode::io, fmt::format("{}: no frames (.hdr, .exr, .pfm, .tif) in {}",
                                              scene.source, spec.string())};
    return out;
  }
  if (!fs::exists(spec, ec))
    return Error{ErrorCode::io,
                 fmt::format("{}: frames {} do not exist", scene.source, spec.string())};
  if (!frame_format_of(spec.string()))
    return Error{ErrorCode::usage, scene.source + ": " + not_a_frame_message(spec.string())};
  out.push_back({0, spec.string()});
  return out;
}

}  // namespace hdrcast
