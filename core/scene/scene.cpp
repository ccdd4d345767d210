// Scene file parsing with nlohmann-json: defaults, types, ranges and unknown fields checked.
#include "scene/scene.h"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "scene/frame_format.h"
#include "scene/live_param_table.h"
#include "scene/soak_bounds.h"

namespace hdrcast {
namespace {

using nlohmann::json;

struct SceneError {
  std::string message;
  ErrorCode code = ErrorCode::format;  // usage: a soak bound, refused as --fail-if's are
};

std::string shown(const json& v) {
  std::string s = v.dump();
  return s.size() > 60 ? s.substr(0, 57) + "..." : s;
}

// Reads the fields of one JSON object into a struct, checking each and refusing unknown ones.
class Fields {
 public:
  Fields(const json& obj, std::string path, const std::string& source)
      : obj_(obj), path_(std::move(path)), source_(source) {
    if (!obj_.is_object()) fail("", fmt::format("expected an object, got {}", shown(obj_)));
  }

  void number(const char* key, double& out, double lo, double hi, bool lo_open = false) {
    const json* v = take(key);
    if (!v) return;
    const char* open = lo_open ? "(" : "[";
    if (!v->is_number() || (lo_open ? !(v->get<double>() > lo) : !(v->get<double>() >= lo)) ||
        !(v->get<double>() <= hi))
      fail(key, fmt::format("expected a number in {}{:g}, {:g}], got {}", open, lo, hi, shown(*v)));
    out = v->get<double>();
  }
  void integer(const char* key, int& out, int lo, int hi) {
    const json* v = take(key);
    if (!v) return;
    if (!v->is_number_integer() || v->get<int64_t>() < lo || v->get<int64_t>() > hi)
      fail(key, fmt::format("expected a whole number in [{}, {}], got {}", lo, hi, shown(*v)));
    out = int(v->get<int64_t>());
  }
  // A live parameter, by its range in the table (live_param_table.h).
  void live(const char* name, Scene& s) {
    const LiveParamSpec& p = *find_live_param(name);
    if (p.kind == LiveParamKind::integer)
      integer(p.scene_key, *p.integer_in(s), int(p.lo), int(p.hi));
    else
      number(p.scene_key, *p.number_in(s), p.lo, p.hi, p.lo_open);
  }
  void boolean(const char* key, bool& out) {
    const json* v = take(key);
    if (!v) return;
    if (!v->is_boolean()) fail(key, fmt::format("expected true or false, got {}", shown(*v)));
    out = v->get<bool>();
  }
  void text(const char* key, std::string& out) {
    const json* v = take(key);
    if (!v) return;
    if (!v->is_string() || v->get<std::string>().empty())
      fail(key, fmt::format("expected a non-empty string, got {}", shown(*v)));
    out = v->get<std::string>();
  }
  template <class E>
  void choice(const char* key, E& out, const std::vector<E>& options) {
    const json* v = take(key);
    if (!v) return;
    std::string names;
    for (E o : options) {
      names += (names.empty() ? "" : ", ") + std::string(to_string(o));
      if (v->is_string() && v->get<std::string>() == to_string(o)) {
        out = o;
        return;
      }
    }
    fail(key, fmt::format("expected one of {}, got {}", names, shown(*v)));
  }
  void color(const char* key, std::array<double, 3>& out) {
    const json* v = take(key);
    if (!v) return;
    bool ok = v->is_array() && v->size() == 3;
    for (size_t i = 0; ok && i < 3; ++i)
      ok = (*v)[i].is_number() && (*v)[i].get<double>() >= 0 && (*v)[i].get<double>() <= 1e6;
    if (!ok) fail(key, fmt::format("expected three numbers in [0, 1e6], got {}", shown(*v)));
    for (size_t i = 0; i < 3; ++i) out[i] = (*v)[i].get<double>();
  }
  void size(const char* key, int& w, int& h) {
    const json* v = take(key);
    if (!v) return;
    int64_t a = 0, b = 0;
    if (v->is_array() && v->size() == 2 && (*v)[0].is_number_integer() &&
        (*v)[1].is_number_integer()) {
      a = (*v)[0].get<int64_t>();
      b = (*v)[1].get<int64_t>();
    } else if (v->is_string()) {
      std::istringstream in(v->get<std::string>());
      char x = 0;
      std::string rest;
      if (!(in >> a >> x >> b) || x != 'x' || (in >> rest)) a = 0;
    }
    if (a < 16 || b < 16 || a > 8192 || b > 8192)
      fail(key,
           fmt::format("expected \"WxH\" or [W, H] with 16 <= W, H <= 8192, got {}", shown(*v)));
    w = int(a);
    h = int(b);
  }
  // An array of strings, each checked by `valid` (empty: fine, else why not).
  template <class Check>
  void strings(const char* key, std::vector<std::string>& out, Check valid) {
    const json* v = take(key);
    if (!v) return;
    if (!v->is_array()) fail(key, fmt::format("expected an array of strings, got {}", shown(*v)));
    out.clear();
    for (size_t i = 0; i < v->size(); ++i) {
      const json& e = (*v)[i];
      const std::string at = fmt::format("{}[{}]", key, i);
      if (!e.is_string()) fail(at, fmt::format("expected a string, got {}", shown(e)));
      if (const std::string why = valid(e.get<std::string>()); !why.empty())
        fail(at, why, ErrorCode::usage);
      out.push_back(e.get<std::string>());
    }
  }
  // A sub-object, if present; presence is reported to the caller.
  std::optional<Fields> object(const char* key) {
    const json* v = take(key);
    if (!v) return std::nullopt;
    return Fields(*v, field(key), source_);
  }
  bool has(const char* key) const { return obj_.contains(key); }

  // Refuses any field that no reader asked for.
  void finish() const {
    for (auto it = obj_.begin(); it != obj_.end(); ++it)
      if (std::find(known_.begin(), known_.end(), it.key()) == known_.end()) {
        std::string list;
        for (const auto& k : known_) list += (list.empty() ? "" : ", ") + k;
        throw SceneError{
            fmt::format("{}: unknown field '{}' (known here: {})", source_, field(it.key()), list)};
      }
  }

 private:
  const json* take(const char* key) {
    known_.emplace_back(key);
    auto it = obj_.find(key);
    return it == obj_.end() ? nullptr : &*it;
  }
  std::string field(const std::string& key) const {
    return path_.empty() ? key : path_ + "." + key;
  }
  [[noreturn]] void fail(const std::string& key, const std::string& what,
                         ErrorCode code = ErrorCode::format) const {
    throw SceneError{
        fmt::format("{}: field '{}': {}", source_, key.empty() ? path_ : field(key), what), code};
  }

  const json& obj_;
  std::string path_;
  const std::string& source_;
  std::vector<std::string> known_;
};

void read_scene(Fields& f, Scene& s) {
  f.text("name", s.name);
  f.text("frames", s.frames);
  f.number("fps", s.fps, 0.0, 1000.0, true);
  f.boolean("loop", s.loop);
  f.boolean("follow", s.follow);
  f.boolean("mixed_sizes", s.mixed_sizes);
  f.text("layer", s.layer);
  if (auto k = f.object("soak")) {
    k->strings("fail_if", s.soak_fail_if, [](const std::string& text) {
      auto b = parse_figure_bound(text);
      return b ? std::string() : b.error().message;
    });
    k->finish();
  }
  f.choice("view", s.view, {ViewKind::direct, ViewKind::envmap});
  if (auto k = f.object("key")) {
    k->number("delta", s.key.delta, 1e-20, 1.0);
    k->integer("subsample", s.key.subsample, 1, 64);
    k->number("ignore_dark", s.key.ignore_dark, 0.0, 0.49);
    k->number("ignore_bright", s.key.ignore_bright, 0.0, 0.49);
    k->finish();
  }
  if (auto a = f.object("adaptation")) {
    a->choice("mode", s.adaptation.mode,
              {AdaptMode::none, AdaptMode::clamp, AdaptMode::exp, AdaptMode::asym});
    if (s.adaptation.mode == AdaptMode::asym) {  // HDRP's defaults: faster into the light
      s.adaptation.speed_up = 3.0;
      s.adaptation.speed_down = 1.0;
    }
    a->live("speed_up", s);
    a->live("speed_down", s);
    a->number("clamp_stops", s.adaptation.clamp_stops, 0.0, 20.0, true);
    a->number("fixed_key", s.adaptation.fixed_key, 1e-30, 1e30);
    a->boolean("cut_detection", s.adaptation.cut_detection);
    a->number("cut_stops", s.adaptation.cut_stops, 0.0, 60.0, true);
    a->number("smoothing", s.adaptation.smoothing, 0.0, 10.0);
    a->finish();
  }
  if (auto t = f.object("tonemap")) {
    t->live("middle_grey", s);
    t->live("white", s);
    t->live("exposure_bias", s);
    t->boolean("mirror", s.tonemap.mirror);
    t->choice("srgb", s.tonemap.srgb, {SrgbQuality::exact, SrgbQuality::fast});
    t->finish();
  }
  if (auto e = f.object("encode")) {
    e->live("quality", s);
    e->live("hdr_max_stops", s);
    e->finish();
  }
  if (auto b = f.object("bloom")) {
    BloomSettings bloom;
    b->number("threshold", bloom.threshold, 0.0, 1e6);
    b->number("offset", bloom.offset, 0.0, 1e6, true);
    b->number("strength", bloom.strength, 0.0, 100.0);
    b->finish();
    s.bloom = bloom;
  }
  f.boolean("blue_shift", s.blue_shift);
  EnvmapSettings& v = s.envmap;
  f.size("size", v.width, v.height);
  if (auto c = f.object("camera")) {
    c->number("distance", v.camera.distance, 0.0, 1e4, true);
    c->number("elevation_deg", v.camera.elevation_deg, -89.0, 89.0);
    c->number("degrees_per_second", v.camera.degrees_per_second, -3600.0, 3600.0);
    c->number("start_deg", v.camera.start_deg, -360.0, 360.0);
    c->number("fov_deg", v.camera.fov_deg, 1.0, 170.0);
    c->finish();
  }
  if (auto o = f.object("object")) {
    o->choice("shape", v.object.shape, {ShapeKind::sphere, ShapeKind::torus});
    o->number("radius", v.object.radius, 0.0, 1e4, true);
    o->number("minor_radius", v.object.minor_radius, 0.0, 1e4, true);
    o->color("color", v.object.color);
    o->number("reflectivity", v.object.reflectivity, 0.0, 1.0);
    o->finish();
  }
  if (auto e = f.object("environment")) {
    e->integer("face_size", v.face_size, 4, 1024);
    e->choice("mode", v.mode, {EnvmapMode::mirror, EnvmapMode::exact});
    e->boolean("background", v.background);
    e->finish();
  }
  f.finish();
  if (s.view == ViewKind::direct)
    for (const char* k : {"size", "camera", "object", "environment"})
      if (f.has(k))
        throw SceneError{
            fmt::format("{}: field '{}' is only for \"view\": \"envmap\"", s.source, k)};
  if (v.camera.distance <=
      v.object.radius + (v.object.shape == ShapeKind::torus ? v.object.minor_radius : 0))
    throw SceneError{
        fmt::format("{}: field 'camera.distance': {:g} puts the camera inside the object", s.source,
                    v.camera.distance)};
}

}  // namespace

std::string_view to_string(ViewKind v) {
  return v == ViewKind::direct ? "direct" : "envmap";
}
std::string_view to_string(AdaptMode m) {
  switch (m) {
    case AdaptMode::none:
      return "none";
    case AdaptMode::clamp:
      return "clamp";
    case AdaptMode::exp:
      return "exp";
    case AdaptMode::asym:
      return "asym";
  }
  return "?";
}
std::string_view to_string(ShapeKind s) {
  return s == ShapeKind::sphere ? "sphere" : "torus";
}
std::string_view to_string(EnvmapMode s) {
  return s == EnvmapMode::mirror ? "mirror" : "exact";
}
std::string_view to_string(SrgbQuality q) {
  return q == SrgbQuality::fast ? "fast" : "exact";
}
std::optional<AdaptMode> adapt_mode_from_string(std::string_view s) {
  for (AdaptMode m : {AdaptMode::none, AdaptMode::clamp, AdaptMode::exp, AdaptMode::asym})
    if (s == to_string(m)) return m;
  return std::nullopt;
}

Result<void> apply_scene_json(Scene& scene, std::string_view json_text, const std::string& source) {
  json doc;
  try {
    doc = json::parse(json_text);
  } catch (const json::parse_error& e) {
    return Error{ErrorCode::format,
                 fmt::format("{}: byte {}: not valid JSON: {}", source, e.byte,
                             std::string(e.what()).substr(std::string(e.what()).find(':') + 2))};
  } catch (const json::exception& e) {  // e.g. a number beyond double's range (out_of_range)
    return Error{ErrorCode::format, fmt::format("{}: not usable JSON: {}", source, e.what())};
  }
  Scene s = scene;  // applied whole or not at all
  try {
    Fields f(doc, "", source);
    read_scene(f, s);
  } catch (const SceneError& e) {
    return Error{e.code, e.message};
  } catch (const json::exception& e) {
    return Error{ErrorCode::format, fmt::format("{}: {}", source, e.what())};
  }
  scene = std::move(s);
  return {};
}

Result<Scene> parse_scene(std::string_view json_text, const std::string& source,
                          const std::string& base_dir) {
  Scene s;
  s.source = source;
  s.base_dir = base_dir;
  s.frames = "%04d.hdr";
  s.name = std::filesystem::path(base_dir.empty() ? "." : base_dir).filename().string();
  if (auto r = apply_scene_json(s, json_text, source); !r) return r.error();
  return s;
}

Result<Scene> load_scene(const std::string& spec) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path p(spec);
  auto read_file = [&](const fs::path& file) -> Result<Scene> {
    std::ifstream in(file, std::ios::binary);
    if (!in) return Error{ErrorCode::io, fmt::format("{}: cannot open scene file", file.string())};
    std::stringstream text;
    text << in.rdbuf();
    if (text.str().size() > (1u << 20))
      return Error{ErrorCode::limit,
                   fmt::format("{}: scene file larger than 1 MiB", file.string())};
    return parse_scene(text.str(), file.string(), file.parent_path().string());
  };
  auto from_frames = [&](const std::string& frames, const std::string& name) {
    Scene s;
    s.source = spec;
    s.frames = frames;
    s.name = name;
    return s;
  };
  if (spec.find('%') != std::string::npos)
    return from_frames(spec, p.parent_path().filename().string());
  if (fs::is_directory(p, ec)) {
    if (fs::is_regular_file(p / "scene.json", ec)) return read_file(p / "scene.json");
    auto files = frame_files_of_folder(p.string());
    if (!files) return files.error();
    if (!files->empty()) return from_frames(p.string(), fs::absolute(p).filename().string());
    return Error{ErrorCode::usage,
                 fmt::format("{}: folder holds neither scene.json nor frames (.hdr, .exr, .pfm, "
                             ".tif)",
                             spec)};
  }
  if (fs::is_regular_file(p, ec)) {
    if (p.extension() == ".json") return read_file(p);
    if (frame_format_of(p.string())) return from_frames(p.string(), p.stem().string());
    if (is_eight_bit_picture(p.string()))
      return Error{ErrorCode::usage, not_a_frame_message(p.string())};
    return Error{ErrorCode::usage,
                 fmt::format("{}: a scene is a .json file, a folder, a frame (.hdr, .exr, .pfm, "
                             ".tif) or a printf pattern such as frames/%04d.exr",
                             spec)};
  }
  return Error{ErrorCode::io, fmt::format("{}: no such scene file, folder or frame", spec)};
}

bool holds_frame_files(const std::string& folder) {
  namespace fs = std::filesystem;
  std::error_code ec;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec))
    if (frame_format_of(it->path().string())) return true;
  return false;
}

std::string scene_to_json(const Scene& s) {
  json j;
  j["name"] = s.name;
  j["frames"] = s.frames;
  j["fps"] = s.fps;
  j["loop"] = s.loop;
  j["follow"] = s.follow;
  j["mixed_sizes"] = s.mixed_sizes;
  if (!s.layer.empty()) j["layer"] = s.layer;
  if (!s.soak_fail_if.empty()) j["soak"] = {{"fail_if", s.soak_fail_if}};
  j["view"] = std::string(to_string(s.view));
  j["key"] = {{"delta", s.key.delta},
              {"subsample", s.key.subsample},
              {"ignore_dark", s.key.ignore_dark},
              {"ignore_bright", s.key.ignore_bright}};
  const auto& a = s.adaptation;
  j["adaptation"] = {{"mode", std::string(to_string(a.mode))},
                     {"speed_up", a.speed_up},
                     {"speed_down", a.speed_down},
                     {"clamp_stops", a.clamp_stops},
                     {"fixed_key", a.fixed_key},
                     {"cut_detection", a.cut_detection},
                     {"cut_stops", a.cut_stops},
                     {"smoothing", a.smoothing}};
  j["tonemap"] = {{"middle_grey", s.tonemap.middle_grey},
                  {"white", s.tonemap.white},
                  {"exposure_bias", s.tonemap.exposure_bias},
                  {"mirror", s.tonemap.mirror},
                  {"srgb", to_string(s.tonemap.srgb)}};
  j["encode"] = {{"quality", s.quality}, {"hdr_max_stops", s.hdr_max_stops}};
  if (s.bloom)
    j["bloom"] = {{"threshold", s.bloom->threshold},
                  {"offset", s.bloom->offset},
                  {"strength", s.bloom->strength}};
  j["blue_shift"] = s.blue_shift;
  if (s.view == ViewKind::envmap) {
    const auto& v = s.envmap;
    j["size"] = fmt::format("{}x{}", v.width, v.height);
    j["camera"] = {{"distance", v.camera.distance},
                   {"elevation_deg", v.camera.elevation_deg},
                   {"degrees_per_second", v.camera.degrees_per_second},
                   {"start_deg", v.camera.start_deg},
                   {"fov_deg", v.camera.fov_deg}};
    j["object"] = {{"shape", std::string(to_string(v.object.shape))},
                   {"radius", v.object.radius},
                   {"minor_radius", v.object.minor_radius},
                   {"color", v.object.color},
                   {"reflectivity", v.object.reflectivity}};
    j["environment"] = {{"face_size", v.face_size},
                        {"mode", std::string(to_string(v.mode))},
                        {"background", v.background}};
  }
  return j.dump(2);
}

}  // namespace hdrcast
