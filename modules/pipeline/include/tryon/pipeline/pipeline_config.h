#pragma once
// Every parameter of `tryon animate` / `tryon demo` in one value, read from and
// written to JSON so a run can be repeated exactly (the configuration used is
// written into the output folder as config.json).
//
// JSON form (docs/pipeline.md has the full schema): the structs below, one
// object per struct, keys = field names, every key optional (the defaults
// below). An unknown key, a wrong type or a value outside its range is an
// InvalidInput naming the key by its JSON pointer ("/motion/fps").
//   {"body": {"file": "", "groups": [], "scale": 1, "mannequin": {"height": 1.75, ...},
//             "faces": 12894, "seed": 0},
//    "reshape": null | {"height": 1.80, "shoulder_width": 0.40, ...},
//    "garments": [{"file": "", "generate": "suit", "ease": 0.015, "faces": 0, ...}],
//    "motion": {"bvh": "", "walk": {"duration_s": 4, ...}, "first_frame": 0, "last_frame": -1,
//               "fps": 30, "rest_alignment": "absolute", "mapping": ""},
//    "refit": {"enabled": true, "min_clearance": 0.002, "template": ""},
//    "rig": {"source": "auto", "skeleton": "", "mapping": "", "skinning": "lbs", "contact": "resolve",
//            "contact_gap": 0.01},
//    "bind": {"max_triangles": 8, "max_distance": 0.05},
//    "verify": {"every_frame": true, "clearance_threshold": 0, "allow_contact": false,
//               "contact_response": "on", "response_clearance": 0.001, "response_untangle_passes": 24,
//               "continuous": "auto", "continuous_budget": 2e8},
//    "output": {"glb": true, "glb_fps": 10, "glb_max_frames": 120, "width": 640, "height": 480,
//               "strip_frames": 8, "video": true, "video_fps": 12, "worst_frames": 3,
//               "viewer": true, "viewer_max_bytes": 10000000, "frames": "off", "frame_list": []}}
#include "tryon/body/mannequin.h"
#include "tryon/motion/procedural_walk.h"

#include <nlohmann/json_fwd.hpp>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace tryon::pipeline {

struct BodySource {
  /// A mesh file; empty: the generated mannequin at `mannequin` parameters.
  std::string file;
  std::vector<std::string> groups;  ///< file only: face groups to keep
  double scale = 1.0;               ///< file only: multiply coordinates (0.1 for decimetres)
  body::BodyParameters mannequin = body::default_body_parameters();
  int faces = 12894;  ///< mannequin face count
  std::uint64_t seed = 0;
};

struct GarmentSource {
  /// A mesh file; empty: a garment generated for the template body.
  std::string file;
  std::vector<std::string> groups;
  double scale = 1.0;
  std::string generate = "suit";  ///< shirt | trousers | suit
  double ease = 0.015;            ///< generated only, metres
  int faces = 0;                  ///< generated only; 0 = the type's default
};

struct MotionSource {
  /// A BVH file; empty: the generated walk.
  std::string bvh;
  motion::WalkOptions walk;
  int first_frame = 0;   ///< source frames, inclusive
  int last_frame = -1;   ///< inclusive; -1 = the last
  double fps = 30.0;     ///< frames are subsampled to this rate (never upsampled)
  int step = 0;          ///< (0, 100000]: every step-th source frame instead (fps is then ignored); 0: from fps
  /// "absolute" (default): our bones take the source's bone directions, so a
  /// source whose rest pose differs from our bind pose (CMU rests with the
  /// thighs splayed; a body rigged with vertical legs would cross them under
  /// "relative") still gives the captured pose. "relative": docs/motion.md.
  std::string rest_alignment = "absolute";
  /// How position channels of joints below the root are read (motion/bvh.h):
  /// "auto" (default: the reading that keeps the joints nearer their OFFSET,
  /// detected per file), "absolute" (they replace OFFSET) or "relative"
  /// (added to it: MakeHuman's pose files).
  std::string position_channels = "auto";
  std::string mapping;   ///< joint mapping override file, optional
};

struct RefitSettings {
  bool enabled = true;           ///< refit the garments when the body is reshaped
  double min_clearance = 0.002;  ///< metres
  /// The body the garment files were made for, when `body.file` is another
  /// (reshaped) body of its topology: read with the body's groups and scale,
  /// and refused before any work unless its vertex and face counts are the
  /// body's. Empty: the body file is its own template.
  std::string template_body;
};

struct RigSettings {
  /// Where the skeleton and skin weights come from: "auto" (default: the body
  /// file's own rig when it has one, a glTF or FBX with a skin, see
  /// rig/avatar_rig.h; else embedded), "file" (the body file's own rig, refused
  /// if it has none) or "embed" (ours embedded and bone-heat weights, whatever
  /// the file holds).
  std::string source = "auto";
  std::string skeleton;  ///< skeleton file to use instead of embedding; empty = embed
  /// The body's own rig: a joint mapping override file (motion/joint_mapping.h's
  /// format, naming the avatar's joints), optional.
  std::string mapping;
  std::string skinning = "lbs";  ///< "lbs" (linear blend) or "dqs" (dual quaternion)
  /// Body self-contact after skinning (contact/body_contact.h): "resolve"
  /// (parts pushed to a shared contact surface, then proven free of
  /// self-intersection) or "off" (the skinned body as it is).
  std::string contact = "resolve";
  double contact_gap = 0.01;  ///< metres left between parts in contact (room for the garments there), [0, 0.05]
};

struct BindSettings {
  int max_triangles = 8;       ///< m of the coat-to-mesh binding
  double max_distance = 0.05;  ///< metres
};

struct VerifySettings {
  bool every_frame = true;  ///< false: only the rest pose, the first and the last frame
  double clearance_threshold = 0.0;  ///< verify::VerifyOptions, docs/verify.md
  bool allow_contact = false;
  bool compute_clearance = true;
  bool check_body_self_intersections = true;
  /// Garment contact response after deformation (contact/garment_response.h):
  /// "on" (violations pushed out, the frame verified again) or "off". Each
  /// frame's raw verdict (before any response) is reported either way.
  std::string contact_response = "on";
  /// Metres a pushed garment vertex ends outside the body, (0, 0.05]; above
  /// clearance_threshold.
  double response_clearance = 0.001;
  /// Passes of the untangling of the garment face pairs the response's
  /// pushes made cross (contact::GarmentResponseOptions::untangle_passes;
  /// 0: off).
  int response_untangle_passes = 24;
  /// The continuous-time proof between consecutive verified frames
  /// (verify/continuous_verifier.h): "on" (every interval), "auto" (intervals
  /// in order until their work, the face pairs the box tests leave plus the
  /// contact queries, has reached continuous_budget; the rest are reported
  /// unchecked, never clean) or "off". Needs every_frame. The budget counts
  /// work, not seconds, so that the same run checks the same intervals on any
  /// machine (about 3 million units a second on 2 cores, so the default is
  /// about 70 seconds; the demo's 1,127 intervals take 3.0e7).
  std::string continuous = "auto";
  double continuous_budget = 2e8;
};

struct OutputSettings {
  bool glb = true;
  double glb_fps = 10.0;    ///< garment morph targets are baked at this rate
  int glb_max_frames = 120;
  int width = 640, height = 480;  ///< pictures
  int strip_frames = 8;     ///< frames in the strip picture
  bool video = true;        ///< animation.mp4 when ffmpeg is installed
  double video_fps = 12.0;
  int worst_frames = 3;     ///< worst frames rendered in the report
  bool pictures = true;     ///< rest.png, strip.png and the worst frames
  /// viewer.bin, the 3D viewer's reduced copy of the animation embedded in
  /// report.html (docs/report.md): every verified frame, or every n-th and
  /// each event's worst frame, so that it stays within viewer_max_bytes.
  bool viewer = true;
  int viewer_max_bytes = 10000000;
  /// Each verified frame's meshes as verified (after the contact response),
  /// for `tryon verify --frames` or another tool: "off", "obj" or "ply".
  /// Written to frames/ (body_<k> and garment_<k>, k the output frame, and
  /// rest_body, rest_garment); with several garments one folder each,
  /// frames/<index>_<name>/, each with the body.
  std::string frames = "off";
  /// Output frames to write (empty: every verified frame); an index that is
  /// not a verified frame is refused.
  std::vector<int> frame_list;
};

struct PipelineConfig {
  BodySource body;
  /// Reshape the body to these parameters before rigging (a mannequin body is
  /// generated at them; the template stays `body.mannequin`).
  std::optional<body::BodyParameters> reshape;
  std::vector<GarmentSource> garments = {GarmentSource{}};
  MotionSource motion;
  RefitSettings refit;
  RigSettings rig;
  BindSettings bind;
  VerifySettings verify;
  OutputSettings output;
};

/// A parameter set {"height": 1.80, "shoulder_width": ..., ...} (metres; keys
/// left out keep their value in `defaults`; unknown keys refused), checked by
/// body::check_body_parameters. Throws InvalidInput naming `name` and the key.
body::BodyParameters parse_body_parameters(const nlohmann::json& j, const std::string& name,
                                           const body::BodyParameters& defaults);
/// The parameters in that form (every key).
nlohmann::json parameters_to_json(const body::BodyParameters& parameters);
/// Reads a parameter file of that form.
body::BodyParameters read_body_parameters(const std::filesystem::path& path, const body::BodyParameters& defaults);

/// The configuration with every file name absolute (relative to the current
/// folder), so that a written config.json names the same files from anywhere.
PipelineConfig with_absolute_paths(PipelineConfig config);

/// Parses the JSON form above. Relative file paths are resolved against
/// `base_dir` (the configuration file's folder). Throws InvalidInput naming
/// `name` and the JSON pointer of the offending key.
PipelineConfig parse_pipeline_config(const nlohmann::json& j, const std::string& name,
                                     const std::filesystem::path& base_dir = {});
/// Reads and parses a configuration file (IoError if it cannot be read).
PipelineConfig read_pipeline_config(const std::filesystem::path& path);
/// Every field, so that parse_pipeline_config(config_to_json(c)) == c.
nlohmann::json config_to_json(const PipelineConfig& config);
/// Throws InvalidInput naming the first field out of range (no file access).
void check_pipeline_config(const PipelineConfig& config);
/// Throws InvalidInput "<pointer> <path>: no such file" for the first file
/// the configuration names (body, garments, motion, mapping, skeleton) that
/// does not exist or is a folder: checked before check_pipeline_config, so
/// that a typo is named as such and not by a rule the missing file breaks.
void check_pipeline_inputs(const PipelineConfig& config);

}  // namespace tryon::pipeline
