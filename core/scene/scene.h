// A scene: what to play and how (docs/SPEC.md §6). Every field has a default; the parser names
// the file and the field for an unknown field, a wrong type or a value out of range.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "base/error.h"
#include "scene/srgb_quality.h"

namespace hdrcast {

enum class ViewKind { direct, envmap };
enum class AdaptMode { none, clamp, exp, asym };
enum class ShapeKind { sphere, torus };
enum class EnvmapMode { mirror, exact };
std::string_view to_string(ViewKind v);
std::string_view to_string(AdaptMode m);
std::string_view to_string(ShapeKind s);
std::string_view to_string(EnvmapMode s);
std::string_view to_string(SrgbQuality q);
std::optional<AdaptMode> adapt_mode_from_string(std::string_view s);

struct KeySettings {
  double delta = 1e-4;       // exp(mean(log(delta + L)))
  int subsample = 1;         // every k-th pixel in x and y
  double ignore_dark = 0.0;  // robust metering: fractions of the log histogram left out
  double ignore_bright = 0.0;
  // Whether the key is an estimate of the mean over every pixel (some left out).
  bool estimated() const { return subsample > 1 || ignore_dark > 0 || ignore_bright > 0; }
  bool operator==(const KeySettings&) const = default;
};

struct AdaptationSettings {
  AdaptMode mode = AdaptMode::exp;
  // exp: rates in 1/s, the gap closes by 1 - 2^(-dt * speed) per step; 0.8745 is the SDK's
  // 2 % per frame at 30 fps (time constant about 1.65 s). asym: stops per second (Unreal's
  // linear-far, exponential-near rule; HDRP's 3 up and 1 down by default).
  double speed_up = 0.8745;
  double speed_down = 0.8745;
  double clamp_stops = 0.0144;  // clamp: the most the key may move per frame, in stops (1 %)
  double fixed_key = 0.18;      // none: the adapted luminance used for every frame
  bool cut_detection = false;   // jump to the new key on a scene cut
  double cut_stops = 3.0;       // a change larger than this between frames is a cut
  double smoothing = 0.2;       // s: low-pass on log2(key) ahead of every mode (anti-pumping)
};

struct ToneSettings {
  double middle_grey = 0.18;
  double white = 4.0;          // luminance mapped to 1; <= 0 means no white point
  double exposure_bias = 0.0;  // stops
  bool mirror = false;         // the SDK's per-channel operator and raw (no sRGB) output
  // exact: every code correctly rounded (a table); fast: a series, 1 level off on about
  // 0.6 % of codes, and no table reads (hdrcast bench tonemap gives both).
  SrgbQuality srgb = SrgbQuality::exact;
};

struct BloomSettings {
  double threshold = 5.0;  // the SDK's bright-pass threshold and offset
  double offset = 10.0;
  double strength = 1.0;
  bool operator==(const BloomSettings&) const = default;
};

struct CameraSettings {
  double distance = 3.0;
  double elevation_deg = 15.0;
  double degrees_per_second = 20.0;
  double start_deg = 0.0;
  double fov_deg = 60.0;
};

struct ObjectSettings {
  ShapeKind shape = ShapeKind::sphere;
  double radius = 1.0;
  double minor_radius = 0.35;                     // torus tube
  std::array<double, 3> color = {0.0, 0.0, 0.4};  // the SDK's modelColor
  double reflectivity = 0.2;                      // the SDK's lerp(model, env, 0.2)
};

struct EnvmapSettings {
  int width = 1280;
  int height = 720;
  int face_size = 256;  // cube map face, texels
  EnvmapMode mode = EnvmapMode::mirror;
  bool background = true;  // draw the environment behind the object
  CameraSettings camera;
  ObjectSettings object;
};

struct Scene {
  std::string name;
  std::string source;    // the scene file, or what the scene was made from
  std::string frames;    // printf pattern, one file or a folder, relative to base_dir
  std::string base_dir;  // folder that relative paths start from
  double fps = 30.0;
  bool loop = true;
  // A sequence folder that grows while it plays (a renderer writing frames): new frames are
  // played as they are closed or renamed into place; the end waits for the next one.
  bool follow = false;
  // Frames may differ in size; else every frame must have the first one's (another is
  // skipped, counted as `size`).
  bool mixed_sizes = false;
  // The layer a multi-layer frame is read from (OpenEXR: the channels' prefix, as Blender's
  // "ViewLayer.Combined"); empty: the unnamed R, G, B, else the first layer that has them.
  std::string layer;
  // `soak`'s bounds the sequence carries ("incoherence > 0.01", soak_bounds.h): a soak of
  // the scene fails when a figure is past one, as with --fail-if.
  std::vector<std::string> soak_fail_if;
  ViewKind view = ViewKind::direct;
  KeySettings key;
  AdaptationSettings adaptation;
  ToneSettings tonemap;
  int quality = 85;
  // The largest boost an Ultra HDR frame's gain map gives (and the largest capacity), stops:
  // what a viewer's HDR screen may show above SDR white at most.
  double hdr_max_stops = 6;
  std::optional<BloomSettings> bloom;
  bool blue_shift = false;
  EnvmapSettings envmap;
};

// Applies the fields of a scene document to `scene` (the others keep their values), with the
// parser's checks and messages: a variant of a scene, such as soak --compare plays.
Result<void> apply_scene_json(Scene& scene, std::string_view json_text, const std::string& source);
// Parses scene JSON text; `source` names it in errors and `base_dir` anchors its paths.
Result<Scene> parse_scene(std::string_view json_text, const std::string& source,
                          const std::string& base_dir);
// SCENE as the command line takes it: a scene file (*.json), a folder holding scene.json, a
// folder of .hdr frames, a single .hdr file or a printf pattern (frames/%04d.hdr).
Result<Scene> load_scene(const std::string& spec);
// Whether `folder` holds frame files (.hdr, .exr, .pfm, .tif) directly (a sequence folder);
// false if it cannot be read.
bool holds_frame_files(const std::string& folder);
// The scene as JSON (every field, defaults included), e.g. for start-up logs and generate.
std::string scene_to_json(const Scene& scene);

}  // namespace hdrcast
