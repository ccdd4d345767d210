// Library folders walked to a bounded depth; each scene's frames listed and its first frame's
// header read once, for the size the channel list shows.
#include "scene/scene_library.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>

#include "rgbe/header.h"
#include "scene/frame_format.h"
#include "scene/frame_sequence.h"

namespace hdrcast {
namespace {

namespace fs = std::filesystem;

constexpr int kMaxDepth = 4;             // folders below a library folder that are searched
constexpr size_t kMaxChannels = 10'000;  // a bound on what one library may hold

bool is_name_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
         c == '_' || c == '-';
}

// The folder a scene's frames are in, canonical so that two spellings of it compare equal.
fs::path canonical_frames_folder(const Scene& s) {
  const fs::path folder(frames_folder(s));
  std::error_code ec;
  const fs::path canonical = fs::weakly_canonical(folder, ec);
  return ec ? folder : canonical;
}

// The output size: an envmap scene's own; a direct view's first readable frame's header.
std::pair<int, int> output_size(const Scene& s, const std::vector<FrameRef>& frames) {
  if (s.view == ViewKind::envmap) return {s.envmap.width, s.envmap.height};
  for (const FrameRef& f : frames) {
    std::ifstream in(f.path, std::ios::binary);
    if (!in) continue;
    std::vector<uint8_t> head(kMaxHeaderBytes + 64);
    in.read(reinterpret_cast<char*>(head.data()), std::streamsize(head.size()));
    head.resize(size_t(in.gcount()));
    if (frame_format_of(f.path) == FrameFormat::openexr) {
      if (const auto size = exr_display_size(head)) return *size;
      break;
    }
    auto header = parse_rgbe_header(head, f.path);
    if (header) return {header->width, header->height};
    break;  // an unreadable first frame (or a PFM, TIFF): the size is unknown until it plays
  }
  return {0, 0};
}

Result<LibraryScene> make_library_scene(Scene scene, const SceneAdjustment& adjust) {
  if (adjust)
    if (auto r = adjust(scene); !r) return r.error();
  auto frames = resolve_frames(scene);
  if (!frames) return frames.error();
  LibraryScene c;
  c.name = url_safe_name(scene.name);
  c.frame_count = frames->size();
  std::tie(c.width, c.height) = output_size(scene, *frames);
  c.scene = std::move(scene);
  return c;
}

struct Found {
  std::vector<fs::path> scene_files;  // *.json
  // Folders holding scene.json (as `hdrcast generate` writes them) or .hdr files.
  std::vector<fs::path> sequence_folders;
};

// One library folder's walk: its root (canonical), whether links may lead out of it, and the
// folders already walked or taken (canonical), so that a link loop or a second way to the same
// folder adds nothing.
struct Walk {
  fs::path root;
  bool links_out = false;
  std::set<fs::path> seen;
  std::vector<std::string>& skipped;
};

bool inside(const fs::path& p, const fs::path& root) {
  const fs::path rel = p.lexically_relative(root);
  return !rel.empty() && *rel.begin() != "..";
}

void walk(const fs::path& dir, int depth, Found& found, Walk& w) {
  std::error_code ec;
  if (!w.seen.insert(fs::weakly_canonical(dir, ec)).second) return;  // a loop, or met before
  std::vector<fs::path> entries;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.empty() || name[0] == '.') continue;  // hidden: editors' and renderers' temporaries
    entries.push_back(it->path());
    if (entries.size() > kMaxChannels) break;
  }
  // By name, links after the rest: a folder met both ways is taken by its own path.
  std::sort(entries.begin(), entries.end(), [](const fs::path& a, const fs::path& b) {
    std::error_code e;
    const bool la = fs::is_symlink(a, e), lb = fs::is_symlink(b, e);
    return la != lb ? lb : a < b;
  });
  for (const fs::path& p : entries) {
    if (fs::is_symlink(p, ec)) {
      const fs::path target = fs::weakly_canonical(p, ec);
      if (!w.links_out && (ec || !inside(target, w.root))) {
        w.skipped.push_back(fmt::format("{}: a link out of the library folder ({}), not followed",
                                        p.string(), ec ? ec.message() : target.string()));
        continue;
      }
    }
    if (fs::is_directory(p, ec)) {
      if (fs::is_regular_file(p / "scene.json", ec) || holds_frame_files(p.string())) {
        if (w.seen.insert(fs::weakly_canonical(p, ec)).second) found.sequence_folders.push_back(p);
      } else if (depth < kMaxDepth) {
        walk(p, depth + 1, found, w);
      }
    } else if (p.extension() == ".json" && fs::is_regular_file(p, ec)) {
      found.scene_files.push_back(p);
    }
  }
}

// Every scene of one library folder.
// A failed adjustment is no skip: it ends the load (`failure`).
void read_library_folder(const fs::path& dir, const SceneAdjustment& adjust, bool links_out,
                         SceneLibrary& out, std::vector<std::string>& sources,
                         std::optional<Error>& failure) {
  Found found;
  std::error_code root_error;
  Walk w{fs::weakly_canonical(dir, root_error), links_out, {}, out.skipped};
  walk(dir, 0, found, w);
  std::set<fs::path> played;  // folders some scene file beside them plays
  std::vector<std::pair<Scene, std::string>> scenes;
  for (const fs::path& file : found.scene_files) {
    auto scene = load_scene(file.string());
    if (!scene) {
      out.skipped.push_back(scene.error().message);
      continue;
    }
    played.insert(canonical_frames_folder(*scene));
    scenes.emplace_back(std::move(*scene), file.string());
  }
  for (const fs::path& folder : found.sequence_folders) {
    std::error_code ec;
    const fs::path canonical = fs::weakly_canonical(folder, ec);
    if (played.count(ec ? folder : canonical)) continue;
    auto scene = load_scene(folder.string());
    if (!scene) {
      out.skipped.push_back(scene.error().message);
      continue;
    }
    scenes.emplace_back(std::move(*scene), folder.string());
  }
  for (auto& [scene, source] : scenes) {
    if (adjust)
      if (auto r = adjust(scene); !r) {
        failure = r.error();
        return;
      }
    auto named = make_library_scene(std::move(scene), {});
    if (!named) {
      out.skipped.push_back(named.error().message);
      continue;
    }
    if (out.scenes.size() >= kMaxChannels) {
      out.skipped.push_back(fmt::format("{}: more than {} channels", dir.string(), kMaxChannels));
      return;
    }
    out.scenes.push_back(std::move(*named));
    sources.push_back(source);
  }
}

}  // namespace

std::string url_safe_name(std::string_view scene_name) {
  std::string out;
  for (char c : scene_name) {
    if (is_name_char(c))
      out += c;
    else if (out.empty() || out.back() != '-')
      out += '-';
  }
  if (out.size() > 64) out.resize(64);
  if (out.empty() || out == "." || out == "..") out = "channel";
  if (out[0] == '.') out[0] = '-';
  return out;
}

bool is_library_folder(const std::string& path) {
  std::error_code ec;
  const fs::path p(path);
  return path.find('%') == std::string::npos && fs::is_directory(p, ec) &&
         !fs::is_regular_file(p / "scene.json", ec) && !holds_frame_files(path);
}

Result<SceneLibrary> load_scene_library(const std::vector<std::string>& sources,
                                        const SceneAdjustment& adjust, bool links_out) {
  SceneLibrary out;
  std::vector<std::string> source_of;  // beside out.scenes: the file or folder it came from
  for (const std::string& source : sources) {
    if (is_library_folder(source)) {
      std::optional<Error> failure;
      read_library_folder(source, adjust, links_out, out, source_of, failure);
      if (failure) return *failure;
      continue;
    }
    auto scene = load_scene(source);
    if (!scene) return scene.error();
    auto named = make_library_scene(std::move(*scene), adjust);
    if (!named) return named.error();
    out.scenes.push_back(std::move(*named));
    source_of.push_back(source);
  }
  std::map<std::string, size_t> by_name;
  for (size_t i = 0; i < out.scenes.size(); ++i) {
    auto [it, inserted] = by_name.emplace(out.scenes[i].name, i);
    if (!inserted)
      return Error{ErrorCode::usage,
                   fmt::format("two channels are named '{}': {} and {} (rename one scene)",
                               out.scenes[i].name, source_of[it->second], source_of[i])};
  }
  if (out.scenes.empty())
    return Error{ErrorCode::usage,
                 fmt::format("no channel to serve: {} hold no playable scene or sequence{}",
                             fmt::join(sources, ", "),
                             out.skipped.empty() ? "" : fmt::format(" ({})", out.skipped.front()))};
  return out;
}

}  // namespace hdrcast
