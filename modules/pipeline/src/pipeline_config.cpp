#include "tryon/pipeline/pipeline_config.h"

#include "tryon/body/garment.h"
#include "tryon/core/atomic_file.h"
#include "tryon/core/errors.h"
#include "tryon/core/json_file.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <map>
#include <set>

namespace tryon::pipeline {

namespace {

using nlohmann::json;

// Reads one JSON object strictly: every key read is remembered, and finish()
// refuses the keys nobody asked for (a typo must not silently use a default).
// A failure names the file, the line of the value (when the text is known:
// `lines`, json_value_lines) and its JSON pointer.
class ObjectReader {
 public:
  ObjectReader(const json& j, std::string pointer, const std::string& name, std::filesystem::path base,
               const std::map<std::string, int>* lines = nullptr)
      : j_(j), pointer_(std::move(pointer)), name_(name), base_(std::move(base)), lines_(lines) {
    if (!j_.is_object()) fail(pointer_, "must be an object");
  }

  [[noreturn]] void fail(const std::string& pointer, const std::string& what) const {
    const int line = lines_ ? json_line_of(*lines_, pointer) : 0;
    throw InvalidInput(name_ + (line > 0 ? ":" + std::to_string(line) : "") + ": " + (pointer.empty() ? "/" : pointer) +
                       " " + what);
  }
  std::string at(const std::string& key) const { return pointer_ + "/" + key; }

  const json* find(const std::string& key) {
    seen_.insert(key);
    auto it = j_.find(key);
    if (it == j_.end() || it->is_null()) return nullptr;
    return &*it;
  }

  void number(const std::string& key, double& out) {
    if (const json* v = find(key)) {
      if (!v->is_number()) fail(at(key), "must be a number");
      out = v->get<double>();
      if (!std::isfinite(out)) fail(at(key), "must be finite");
    }
  }
  void integer(const std::string& key, int& out) {
    if (const json* v = find(key)) out = integer_value(*v, at(key));
  }
  void integers(const std::string& key, std::vector<int>& out) {
    if (const json* v = find(key)) {
      if (!v->is_array()) fail(at(key), "must be an array of integers");
      out.clear();
      for (std::size_t i = 0; i < v->size(); ++i) out.push_back(integer_value((*v)[i], at(key) + "/" + std::to_string(i)));
    }
  }
  int integer_value(const json& v, const std::string& pointer) const {
    if (!v.is_number_integer()) fail(pointer, "must be an integer");
    if (v.is_number_unsigned() && v.get<std::uint64_t>() > 2147483647ULL) fail(pointer, "is out of range");
    const auto x = v.get<long long>();
    if (x < -2147483647LL || x > 2147483647LL) fail(pointer, "is out of range");
    return static_cast<int>(x);
  }
  void unsigned64(const std::string& key, std::uint64_t& out) {
    if (const json* v = find(key)) {
      if (!v->is_number_unsigned() && !(v->is_number_integer() && v->get<long long>() >= 0))
        fail(at(key), "must be a non-negative integer");
      out = v->get<std::uint64_t>();
    }
  }
  void boolean(const std::string& key, bool& out) {
    if (const json* v = find(key)) {
      if (!v->is_boolean()) fail(at(key), "must be true or false");
      out = v->get<bool>();
    }
  }
  void string(const std::string& key, std::string& out) {
    if (const json* v = find(key)) {
      if (!v->is_string()) fail(at(key), "must be a string");
      out = v->get<std::string>();
    }
  }
  /// A file name, resolved against the configuration file's folder.
  void path(const std::string& key, std::string& out) {
    string(key, out);
    if (!out.empty() && !base_.empty() && std::filesystem::path(out).is_relative())
      out = std::filesystem::absolute(base_ / out).lexically_normal().string();
  }
  void strings(const std::string& key, std::vector<std::string>& out) {
    if (const json* v = find(key)) {
      if (!v->is_array()) fail(at(key), "must be an array of strings");
      out.clear();
      for (std::size_t i = 0; i < v->size(); ++i) {
        if (!(*v)[i].is_string()) fail(at(key) + "/" + std::to_string(i), "must be a string");
        out.push_back((*v)[i].get<std::string>());
      }
    }
  }
  ObjectReader child(const std::string& key, const json& value) const {
    return {value, at(key), name_, base_, lines_};
  }

  void finish() const {
    for (auto it = j_.begin(); it != j_.end(); ++it)
      if (!seen_.count(it.key())) {
        const std::string token = json_pointer_token(it.key());
        fail(at(token), std::string("is not a known key") + (token != it.key() ? " (\"" + it.key() + "\")" : ""));
      }
  }

 private:
  const json& j_;
  std::string pointer_;
  const std::string& name_;
  std::filesystem::path base_;
  const std::map<std::string, int>* lines_;
  std::set<std::string> seen_;
};

void read_parameters(ObjectReader r, body::BodyParameters& p) {
  for (const body::BodyParameterField& f : body::body_parameter_fields()) r.number(f.name, p.*f.member);
  r.finish();
}


void read_walk(ObjectReader r, motion::WalkOptions& w) {
  r.number("duration_s", w.duration_s);
  r.number("fps", w.fps);
  r.number("cycle_s", w.cycle_s);
  r.number("hip_amplitude_deg", w.hip_amplitude_deg);
  r.number("knee_amplitude_deg", w.knee_amplitude_deg);
  r.number("arm_drop_deg", w.arm_drop_deg);
  r.number("arm_swing_deg", w.arm_swing_deg);
  r.number("elbow_bend_deg", w.elbow_bend_deg);
  r.finish();
}

json walk_to_json(const motion::WalkOptions& w) {
  return {{"duration_s", w.duration_s},
          {"fps", w.fps},
          {"cycle_s", w.cycle_s},
          {"hip_amplitude_deg", w.hip_amplitude_deg},
          {"knee_amplitude_deg", w.knee_amplitude_deg},
          {"arm_drop_deg", w.arm_drop_deg},
          {"arm_swing_deg", w.arm_swing_deg},
          {"elbow_bend_deg", w.elbow_bend_deg}};
}

void require(bool ok, const std::string& what) {
  if (!ok) throw InvalidInput("pipeline configuration: " + what);
}

}  // namespace

json parameters_to_json(const body::BodyParameters& p) {
  json j = json::object();
  for (const body::BodyParameterField& f : body::body_parameter_fields()) j[f.name] = p.*f.member;
  return j;
}

namespace {

// parse_pipeline_config, with the lines of the values when the text is known.
PipelineConfig parse_config(const json& j, const std::string& name, const std::filesystem::path& base_dir,
                            const std::map<std::string, int>* lines) {
  PipelineConfig c;
  ObjectReader root(j, "", name, base_dir, lines);
  if (const json* v = root.find("body")) {
    ObjectReader r = root.child("body", *v);
    r.path("file", c.body.file);
    r.strings("groups", c.body.groups);
    r.number("scale", c.body.scale);
    if (const json* m = r.find("mannequin")) read_parameters(r.child("mannequin", *m), c.body.mannequin);
    r.integer("faces", c.body.faces);
    r.unsigned64("seed", c.body.seed);
    r.finish();
  }
  if (const json* v = root.find("reshape")) {
    body::BodyParameters p = c.body.mannequin;
    read_parameters(root.child("reshape", *v), p);
    c.reshape = p;
  }
  if (const json* v = root.find("garments")) {
    if (!v->is_array()) root.fail("/garments", "must be an array");
    c.garments.clear();
    for (std::size_t i = 0; i < v->size(); ++i) {
      ObjectReader r = root.child("garments/" + std::to_string(i), (*v)[i]);
      GarmentSource g;
      r.path("file", g.file);
      r.strings("groups", g.groups);
      r.number("scale", g.scale);
      r.string("generate", g.generate);
      r.number("ease", g.ease);
      r.integer("faces", g.faces);
      r.finish();
      c.garments.push_back(g);
    }
  }
  if (const json* v = root.find("motion")) {
    ObjectReader r = root.child("motion", *v);
    r.path("bvh", c.motion.bvh);
    if (const json* w = r.find("walk")) read_walk(r.child("walk", *w), c.motion.walk);
    r.integer("first_frame", c.motion.first_frame);
    r.integer("last_frame", c.motion.last_frame);
    r.number("fps", c.motion.fps);
    r.integer("step", c.motion.step);
    r.string("rest_alignment", c.motion.rest_alignment);
    r.string("position_channels", c.motion.position_channels);
    r.path("mapping", c.motion.mapping);
    r.finish();
  }
  if (const json* v = root.find("refit")) {
    ObjectReader r = root.child("refit", *v);
    r.boolean("enabled", c.refit.enabled);
    r.number("min_clearance", c.refit.min_clearance);
    r.path("template", c.refit.template_body);
    r.finish();
  }
  if (const json* v = root.find("rig")) {
    ObjectReader r = root.child("rig", *v);
    r.string("source", c.rig.source);
    r.path("skeleton", c.rig.skeleton);
    r.path("mapping", c.rig.mapping);
    r.string("skinning", c.rig.skinning);
    r.string("contact", c.rig.contact);
    r.number("contact_gap", c.rig.contact_gap);
    r.finish();
  }
  if (const json* v = root.find("bind")) {
    ObjectReader r = root.child("bind", *v);
    r.integer("max_triangles", c.bind.max_triangles);
    r.number("max_distance", c.bind.max_distance);
    r.finish();
  }
  if (const json* v = root.find("verify")) {
    ObjectReader r = root.child("verify", *v);
    r.boolean("every_frame", c.verify.every_frame);
    r.number("clearance_threshold", c.verify.clearance_threshold);
    r.boolean("allow_contact", c.verify.allow_contact);
    r.boolean("compute_clearance", c.verify.compute_clearance);
    r.boolean("check_body_self_intersections", c.verify.check_body_self_intersections);
    r.string("contact_response", c.verify.contact_response);
    r.number("response_clearance", c.verify.response_clearance);
    r.integer("response_untangle_passes", c.verify.response_untangle_passes);
    r.string("continuous", c.verify.continuous);
    r.number("continuous_budget", c.verify.continuous_budget);
    r.finish();
  }
  if (const json* v = root.find("output")) {
    ObjectReader r = root.child("output", *v);
    r.boolean("glb", c.output.glb);
    r.number("glb_fps", c.output.glb_fps);
    r.integer("glb_max_frames", c.output.glb_max_frames);
    r.integer("width", c.output.width);
    r.integer("height", c.output.height);
    r.integer("strip_frames", c.output.strip_frames);
    r.boolean("video", c.output.video);
    r.number("video_fps", c.output.video_fps);
    r.integer("worst_frames", c.output.worst_frames);
    r.boolean("pictures", c.output.pictures);
    r.boolean("viewer", c.output.viewer);
    r.integer("viewer_max_bytes", c.output.viewer_max_bytes);
    r.string("frames", c.output.frames);
    r.integers("frame_list", c.output.frame_list);
    r.finish();
  }
  root.finish();
  try {
    check_pipeline_config(c);
  } catch (const InvalidInput& e) {
    throw InvalidInput(name + ": " + e.what());
  }
  return c;
}

}  // namespace

body::BodyParameters parse_body_parameters(const json& j, const std::string& name,
                                           const body::BodyParameters& defaults) {
  body::BodyParameters p = defaults;
  read_parameters(ObjectReader(j, "", name, {}), p);
  try {
    body::check_body_parameters(p);
  } catch (const InvalidInput& e) {
    throw InvalidInput(name + ": " + e.what());
  }
  return p;
}

body::BodyParameters read_body_parameters(const std::filesystem::path& path, const body::BodyParameters& defaults) {
  return parse_body_parameters(read_json_file(path), path.string(), defaults);
}

PipelineConfig with_absolute_paths(PipelineConfig c) {
  auto absolute = [](std::string& p) {
    if (!p.empty()) p = std::filesystem::absolute(p).lexically_normal().string();
  };
  absolute(c.body.file);
  for (GarmentSource& g : c.garments) absolute(g.file);
  absolute(c.motion.bvh);
  absolute(c.motion.mapping);
  absolute(c.rig.skeleton);
  absolute(c.rig.mapping);
  absolute(c.refit.template_body);
  return c;
}

PipelineConfig parse_pipeline_config(const json& j, const std::string& name, const std::filesystem::path& base_dir) {
  return parse_config(j, name, base_dir, nullptr);
}

PipelineConfig read_pipeline_config(const std::filesystem::path& path) {
  const std::string text = read_file_to_string(path);
  const json j = parse_json_text(text, path.string());
  const std::map<std::string, int> lines = json_value_lines(text);  // after the parse: valid JSON
  return parse_config(j, path.string(), path.parent_path(), &lines);
}

json config_to_json(const PipelineConfig& c) {
  json garments = json::array();
  for (const GarmentSource& g : c.garments)
    garments.push_back({{"file", g.file},
                        {"groups", g.groups},
                        {"scale", g.scale},
                        {"generate", g.generate},
                        {"ease", g.ease},
                        {"faces", g.faces}});
  return {{"body",
           {{"file", c.body.file},
            {"groups", c.body.groups},
            {"scale", c.body.scale},
            {"mannequin", parameters_to_json(c.body.mannequin)},
            {"faces", c.body.faces},
            {"seed", c.body.seed}}},
          {"reshape", c.reshape ? parameters_to_json(*c.reshape) : json(nullptr)},
          {"garments", garments},
          {"motion",
           {{"bvh", c.motion.bvh},
            {"walk", walk_to_json(c.motion.walk)},
            {"first_frame", c.motion.first_frame},
            {"last_frame", c.motion.last_frame},
            {"fps", c.motion.fps},
            {"step", c.motion.step},
            {"rest_alignment", c.motion.rest_alignment},
            {"position_channels", c.motion.position_channels},
            {"mapping", c.motion.mapping}}},
          {"refit",
           {{"enabled", c.refit.enabled}, {"min_clearance", c.refit.min_clearance}, {"template", c.refit.template_body}}},
          {"rig",
           {{"source", c.rig.source},
            {"skeleton", c.rig.skeleton},
            {"mapping", c.rig.mapping},
            {"skinning", c.rig.skinning},
            {"contact", c.rig.contact},
            {"contact_gap", c.rig.contact_gap}}},
          {"bind", {{"max_triangles", c.bind.max_triangles}, {"max_distance", c.bind.max_distance}}},
          {"verify",
           {{"every_frame", c.verify.every_frame},
            {"clearance_threshold", c.verify.clearance_threshold},
            {"allow_contact", c.verify.allow_contact},
            {"compute_clearance", c.verify.compute_clearance},
            {"check_body_self_intersections", c.verify.check_body_self_intersections},
            {"contact_response", c.verify.contact_response},
            {"response_clearance", c.verify.response_clearance},
            {"response_untangle_passes", c.verify.response_untangle_passes},
            {"continuous", c.verify.continuous},
            {"continuous_budget", c.verify.continuous_budget}}},
          {"output",
           {{"glb", c.output.glb},
            {"glb_fps", c.output.glb_fps},
            {"glb_max_frames", c.output.glb_max_frames},
            {"width", c.output.width},
            {"height", c.output.height},
            {"strip_frames", c.output.strip_frames},
            {"video", c.output.video},
            {"video_fps", c.output.video_fps},
            {"worst_frames", c.output.worst_frames},
            {"pictures", c.output.pictures},
            {"viewer", c.output.viewer},
            {"viewer_max_bytes", c.output.viewer_max_bytes},
            {"frames", c.output.frames},
            {"frame_list", c.output.frame_list}}}};
}

void check_pipeline_inputs(const PipelineConfig& c) {
  auto existing_file = [](const std::string& path, const std::string& at) {
    std::error_code ec;
    if (path.empty()) return;
    if (!std::filesystem::exists(path, ec)) throw InvalidInput("pipeline configuration: " + at + " " + path + ": no such file");
    if (std::filesystem::is_directory(path, ec))
      throw InvalidInput("pipeline configuration: " + at + " " + path + ": is a folder, not a file");
  };
  existing_file(c.body.file, "/body/file");
  for (std::size_t i = 0; i < c.garments.size(); ++i) existing_file(c.garments[i].file, "/garments/" + std::to_string(i) + "/file");
  existing_file(c.motion.bvh, "/motion/bvh");
  existing_file(c.motion.mapping, "/motion/mapping");
  existing_file(c.rig.skeleton, "/rig/skeleton");
  existing_file(c.rig.mapping, "/rig/mapping");
  existing_file(c.refit.template_body, "/refit/template");
}

void check_pipeline_config(const PipelineConfig& c) {
  if (c.body.file.empty()) {
    body::check_body_parameters(c.body.mannequin);
    require(c.body.faces >= 1000 && c.body.faces <= 600000, "/body/faces must be in [1000, 600000]");
  } else {
    require(c.body.scale > 0 && std::isfinite(c.body.scale), "/body/scale must be a finite number > 0");
  }
  if (c.reshape) body::check_body_parameters(*c.reshape);
  require(!c.garments.empty(), "/garments must list at least one garment");
  for (std::size_t i = 0; i < c.garments.size(); ++i) {
    const GarmentSource& g = c.garments[i];
    const std::string at = "/garments/" + std::to_string(i);
    if (g.file.empty()) {
      body::GarmentOptions o;
      o.ease = g.ease;
      o.target_faces = g.faces;
      body::check_garment_options(body::parse_garment_type(g.generate), o);
      require(c.body.file.empty(), at + ": a generated garment needs the generated mannequin body");
    } else {
      require(g.scale > 0 && std::isfinite(g.scale), at + "/scale must be a finite number > 0");
    }
  }
  require(c.motion.first_frame >= 0, "/motion/first_frame must be >= 0");
  require(c.motion.last_frame == -1 || c.motion.last_frame >= c.motion.first_frame,
          "/motion/last_frame must be -1 or >= first_frame");
  require(c.motion.fps > 0 && c.motion.fps <= 240, "/motion/fps must be in (0, 240]");
  require(c.motion.step >= 0 && c.motion.step <= 100000, "/motion/step must be in [0, 100000] (0: from fps)");
  require(c.motion.rest_alignment == "relative" || c.motion.rest_alignment == "absolute",
          "/motion/rest_alignment must be 'relative' or 'absolute'");
  require(c.motion.position_channels == "auto" || c.motion.position_channels == "absolute" ||
              c.motion.position_channels == "relative",
          "/motion/position_channels must be 'auto', 'absolute' or 'relative'");
  require(c.refit.min_clearance >= 0 && c.refit.min_clearance <= 0.05, "/refit/min_clearance must be in [0, 0.05] m");
  require(c.refit.template_body.empty() || !c.body.file.empty(),
          "/refit/template needs a body file (/body/file): the generated mannequin is its own template");
  require(c.refit.template_body.empty() || c.refit.enabled,
          "/refit/template needs /refit/enabled: without the refit, garments made for the template would be worn "
          "unchanged on another body");
  require(c.rig.source == "auto" || c.rig.source == "file" || c.rig.source == "embed",
          "/rig/source must be 'auto', 'file' or 'embed'");
  require(c.rig.source != "file" || !c.body.file.empty(), "/rig/source 'file' needs a body file (/body/file) with a skin");
  require(c.rig.source != "file" || c.rig.skeleton.empty(),
          "/rig/source 'file' takes the body file's skeleton: /rig/skeleton must be empty");
  require(c.rig.mapping.empty() || c.rig.source != "embed",
          "/rig/mapping maps the body file's own skeleton: it needs /rig/source 'auto' or 'file'");
  require(c.rig.skinning == "lbs" || c.rig.skinning == "dqs", "/rig/skinning must be 'lbs' or 'dqs'");
  require(c.rig.contact == "resolve" || c.rig.contact == "off", "/rig/contact must be 'resolve' or 'off'");
  require(c.rig.contact_gap >= 0 && c.rig.contact_gap <= 0.05, "/rig/contact_gap must be in [0, 0.05] m");
  require(c.bind.max_triangles >= 1 && c.bind.max_triangles <= 64, "/bind/max_triangles must be in [1, 64]");
  require(c.bind.max_distance > 0 && c.bind.max_distance <= 1, "/bind/max_distance must be in (0, 1] m");
  require(c.verify.clearance_threshold >= 0 && c.verify.clearance_threshold <= 1,
          "/verify/clearance_threshold must be in [0, 1] m");
  require(c.verify.contact_response == "on" || c.verify.contact_response == "off",
          "/verify/contact_response must be 'on' or 'off'");
  require(c.verify.response_untangle_passes >= 0 && c.verify.response_untangle_passes <= 1000,
          "/verify/response_untangle_passes must be in [0, 1000] (0: the garment is not untangled)");
  require(c.verify.response_clearance > 0 && c.verify.response_clearance <= 0.05,
          "/verify/response_clearance must be in (0, 0.05] m");
  require(c.verify.contact_response == "off" || c.verify.response_clearance > c.verify.clearance_threshold,
          "/verify/response_clearance must exceed /verify/clearance_threshold (a pushed vertex must end beyond "
          "the threshold it is judged by)");
  require(c.verify.continuous == "on" || c.verify.continuous == "auto" || c.verify.continuous == "off",
          "/verify/continuous must be 'on', 'auto' or 'off'");
  require(c.verify.continuous_budget > 0 && c.verify.continuous_budget <= 1e15,
          "/verify/continuous_budget must be in (0, 1e15] (face pairs plus queries)");
  require(c.verify.continuous != "on" || c.verify.every_frame,
          "/verify/continuous 'on' needs /verify/every_frame true (intervals join consecutive verified frames)");
  require(c.output.glb_fps > 0 && c.output.glb_fps <= 120, "/output/glb_fps must be in (0, 120]");
  require(c.output.glb_max_frames >= 1 && c.output.glb_max_frames <= 10000, "/output/glb_max_frames must be in [1, 10000]");
  require(c.output.width >= 16 && c.output.width <= 8192 && c.output.height >= 16 && c.output.height <= 8192,
          "/output/width and /output/height must be in [16, 8192]");
  require(c.output.strip_frames >= 1 && c.output.strip_frames <= 64, "/output/strip_frames must be in [1, 64]");
  require(c.output.video_fps > 0 && c.output.video_fps <= 120, "/output/video_fps must be in (0, 120]");
  require(c.output.worst_frames >= 0 && c.output.worst_frames <= 32, "/output/worst_frames must be in [0, 32]");
  require(c.output.viewer_max_bytes >= 100000 && c.output.viewer_max_bytes <= 1000000000,
          "/output/viewer_max_bytes must be in [100000, 1000000000] (bytes of viewer.bin)");
  require(c.output.frames == "off" || c.output.frames == "obj" || c.output.frames == "ply",
          "/output/frames must be 'off', 'obj' or 'ply'");
  for (std::size_t i = 0; i < c.output.frame_list.size(); ++i)
    require(c.output.frame_list[i] >= 0, "/output/frame_list/" + std::to_string(i) + " must be an output frame index >= 0");
  if (c.motion.bvh.empty()) motion::check_walk_options(c.motion.walk);
}

}  // namespace tryon::pipeline
