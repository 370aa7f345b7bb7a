#include "tryon/pipeline/animate.h"

#include "frame_events.h"
#include "frame_records.h"
#include "glb_output.h"
#include "interval_proof.h"
#include "posing.h"
#include "viewer_track.h"
#include "cached_stages.h"

#include "tryon/pipeline/violation_picture.h"

#include "tryon/bind/garment_binding.h"
#include "tryon/body/garment.h"
#include "tryon/contact/body_contact.h"
#include "tryon/contact/garment_response.h"
#include "tryon/core/atomic_file.h"
#include "tryon/core/checksum.h"
#include "tryon/core/errors.h"
#include "tryon/core/json_file.h"
#include "tryon/core/number_text.h"
#include "tryon/core/shared_cache.h"
#include "tryon/core/timing.h"
#include "tryon/io/assimp_reader.h"
#include "tryon/io/mesh_io.h"
#include "tryon/motion/bvh.h"
#include "tryon/motion/joint_mapping.h"
#include "tryon/motion/procedural_walk.h"
#include "tryon/motion/skeleton.h"
#include "tryon/motion/retarget.h"
#include "tryon/refit/refit_garment.h"
#include "tryon/render/annotate.h"
#include "tryon/render/image.h"
#include "tryon/render/renderer.h"
#include "tryon/render/video.h"
#include "tryon/report/gltf_export.h"
#include "tryon/report/report_html.h"
#include "tryon/reshape/measure.h"
#include "tryon/rig/avatar_rig.h"
#include "tryon/rig/bone_heat.h"
#include "tryon/rig/embed_skeleton.h"
#include "tryon/rig/skin_weights_io.h"
#include "tryon/rig/skinning.h"
#include "tryon/validate/intersections.h"
#include "tryon/verify/frame_verifier.h"
#include "tryon/verify/garment_scale.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <numeric>
#include <optional>
#include <set>

namespace tryon::pipeline {

namespace {

using nlohmann::json;
using internal::add_sparse;
using internal::FrameCorrection;
using internal::frame_status_text;
using internal::Motion;
using internal::Poser;
using internal::Rig;
using internal::sparse_difference;
void report_progress(const ProgressCallback& progress, const std::string& stage, int done, int total) {
  if (progress) progress(stage, done, total);
}


json input_file_json(const std::string& role, const std::string& path) {
  return {{"role", role}, {"file", path}, {"fnv1a64", to_hex(file_fnv1a64(path))}};
}

// ---------------------------------------------------------------- inputs

struct Inputs {
  TriangleMesh template_body;  // the body the garments were made for
  TriangleMesh body;           // the body that moves (template or reshaped)
  bool is_reshaped = false;
  std::vector<TriangleMesh> garments;  // as made for the template body
  std::vector<std::string> garment_names;
  std::optional<motion::BvhMotion> bvh;  // read with the inputs: a bad file fails before anything is written
  io::MeshSkin body_skin;                // the body file's own skeleton and weights (rig.source)
  std::optional<rig::AvatarRig> avatar;  // they, carried onto our skeleton: the rig used
  json files = json::array();
};

// Whether the body's own rig is to be read: rig.source "file", or "auto"
// without a skeleton file of ours and with a format that can hold a skin.
bool wants_body_rig(const PipelineConfig& c) {
  if (c.rig.source == "embed" || c.body.file.empty()) return false;
  if (c.rig.source == "file") return true;
  return c.rig.skeleton.empty() && io::is_assimp_extension(io::extension_of(c.body.file));
}

// rig.mapping names the body file's own joints: refused where there are none to name.
void check_rig_mapping_applies(const PipelineConfig& c, const Inputs& in) {
  if (c.rig.mapping.empty() || in.avatar) return;
  throw InvalidInput("/rig/mapping " + c.rig.mapping + " maps the body file's own skeleton, but " +
                     (c.body.file.empty()                                               ? "the body is the generated mannequin"
                      : !io::is_assimp_extension(io::extension_of(c.body.file))         ? c.body.file + " holds no skin"
                      : !c.rig.skeleton.empty()                                         ? "/rig/skeleton is given, so ours is used"
                                                                                        : c.body.file + " has no skeleton with skin weights"));
}

// The body file's mesh and, when its rig is wanted, its skin and the rig made of it.
TriangleMesh read_body(const PipelineConfig& c, const io::MeshReadOptions& ro, Inputs& in) {
  if (!wants_body_rig(c)) return io::read_mesh(c.body.file, ro);
  if (!io::is_assimp_extension(io::extension_of(c.body.file)))
    throw InvalidInput(c.body.file + ": rig.source 'file' needs a body with its own skeleton and skin weights "
                       "(glTF, FBX or Collada); this format holds none");
  try {
    TriangleMesh body = io::read_assimp(c.body.file, ro, nullptr, &in.body_skin);
    if (in.body_skin.empty()) {
      if (c.rig.source == "file")
        throw InvalidInput(c.body.file + ": rig.source 'file': the file has no skeleton with skin weights");
      return body;  // auto: ours is embedded
    }
    const std::string mapping = c.rig.mapping.empty() ? std::string() : read_file_to_string(c.rig.mapping);
    in.avatar = rig::avatar_rig(body, in.body_skin, c.body.file, mapping, c.rig.mapping);
    return body;
  } catch (const InvalidInput& e) {
    if (c.rig.source != "auto") throw;
    // Said, not decided for the user: which rig moves the body is part of the verdict.
    throw InvalidInput(std::string(e.what()) + " (the body file's own rig is used by default, rig.source 'auto'; "
                       "--rig embed, rig.source 'embed', embeds ours instead)");
  }
}

// The source frames the motion has, known before any mesh work: a frame
// range past its end is refused, not clamped.
void check_frame_range(const PipelineConfig& c, int num_frames, const std::string& source) {
  if (c.motion.first_frame > num_frames - 1)
    throw InvalidInput("motion: first_frame " + std::to_string(c.motion.first_frame) + " is past the last frame " +
                       std::to_string(num_frames - 1) + " of " + source);
  if (c.motion.last_frame > num_frames - 1)
    throw InvalidInput("motion: last_frame " + std::to_string(c.motion.last_frame) + " is past the last frame " +
                       std::to_string(num_frames - 1) + " of " + source + " (-1 means the last frame)");
}

Inputs prepare_inputs(const PipelineConfig& c, const std::filesystem::path& template_cache) {
  Inputs in;
  // The motion and the files that shape it first: a bad or short motion is
  // found before the bodies are made (seconds to minutes).
  if (!c.motion.bvh.empty()) {
    in.files.push_back(input_file_json("motion", c.motion.bvh));
    motion::BvhReadOptions read;
    if (c.motion.position_channels != "auto")
      read.non_root_positions = motion::parse_position_channels(c.motion.position_channels);
    in.bvh = motion::read_bvh(c.motion.bvh, read);
    check_frame_range(c, in.bvh->num_frames, c.motion.bvh);
    if (!c.motion.mapping.empty()) {
      // Checked against the built-in skeleton, whose joints every rig has.
      motion::JointMapping mapping = motion::automatic_joint_mapping(*in.bvh, motion::human_skeleton());
      motion::apply_mapping_overrides(mapping, *in.bvh, motion::human_skeleton(), std::filesystem::path(c.motion.mapping));
    }
  } else {
    check_frame_range(c, motion::walk_frame_count(c.motion.walk), "the generated walk");
  }
  if (!c.rig.skeleton.empty()) motion::read_skeleton(c.rig.skeleton);
  std::optional<body::Mannequin> template_mannequin;
  if (c.body.file.empty()) {
    body::MannequinOptions mo;
    mo.target_faces = c.body.faces;
    mo.seed = c.body.seed;
    mo.template_cache = template_cache;
    template_mannequin = body::generate_mannequin(c.body.mannequin, mo);
    in.template_body = template_mannequin->mesh;
    if (c.reshape) {
      in.body = body::generate_mannequin(*c.reshape, mo).mesh;
      in.is_reshaped = true;
    } else {
      in.body = in.template_body;
    }
  } else {
    io::MeshReadOptions ro;
    ro.groups = c.body.groups;
    ro.scale = c.body.scale;
    if (c.reshape)
      throw InvalidInput("reshaping a body read from a file needs a reshape model: reshape it with `tryon reshape` "
                         "first and give the result as the body (and the original as refit.template)");
    in.body = read_body(c, ro, in);
    rig::check_body_size_in_metres(in.body, c.body.file);
    in.files.push_back(input_file_json("body", c.body.file));
    check_rig_mapping_applies(c, in);
    if (c.refit.template_body.empty()) {
      in.template_body = in.body;
    } else {
      // The garments were made for another body: the refit carries them from it
      // to this one vertex by vertex, so it must be this body's topology.
      in.template_body = io::read_mesh(c.refit.template_body, ro);
      rig::check_body_size_in_metres(in.template_body, c.refit.template_body);
      in.files.push_back(input_file_json("refit template", c.refit.template_body));
      refit::check_refit_bodies(in.template_body, in.body, "the refit template " + c.refit.template_body, c.body.file);
    }
  }
  std::map<std::string, int> used_names;
  for (const GarmentSource& g : c.garments) {
    std::string name;
    if (g.file.empty()) {
      body::GarmentOptions go;
      go.ease = g.ease;
      go.target_faces = g.faces;
      go.template_cache = template_cache;
      in.garments.push_back(body::generate_garment(*template_mannequin, body::parse_garment_type(g.generate), go).mesh);
      name = g.generate;
    } else {
      io::MeshReadOptions ro;
      ro.groups = g.groups;
      ro.scale = g.scale;
      in.garments.push_back(io::read_mesh(g.file, ro));
      in.files.push_back(input_file_json("garment", g.file));
      name = std::filesystem::path(g.file).stem().string();
    }
    // Names label nodes in the glb and rows in the report: make them unique.
    std::string unique = name;
    for (int n = 2; used_names.count(unique); ++n) unique = name + "_" + std::to_string(n);
    used_names[unique] = 1;
    in.garment_names.push_back(unique);
  }
  // Every garment is worn on the body in the same units (a garment in
  // centimetres on a body in metres is never called clean).
  for (std::size_t g = 0; g < in.garments.size(); ++g)
    verify::check_garment_on_body(in.template_body.V, in.garments[g].V,
                                  c.body.file.empty()                 ? std::string("the generated mannequin")
                                  : c.refit.template_body.empty()     ? c.body.file
                                                                      : c.refit.template_body,
                                  c.garments[g].file.empty() ? "the generated " + c.garments[g].generate
                                                             : c.garments[g].file);
  if (!c.motion.mapping.empty()) in.files.push_back(input_file_json("joint mapping", c.motion.mapping));
  if (!c.rig.skeleton.empty()) in.files.push_back(input_file_json("skeleton", c.rig.skeleton));
  if (!c.rig.mapping.empty()) in.files.push_back(input_file_json("avatar joint mapping", c.rig.mapping));
  return in;
}


// ---------------------------------------------------------------- rig (cached)


// The body file's own rig (rig/avatar_rig.h), with what the report says of it.
Rig own_rig(const rig::AvatarRig& avatar, const io::MeshSkin& skin, const std::string& file) {
  Rig r;
  r.skeleton = avatar.skeleton;
  r.weights = avatar.weights;
  json mapping = json::object();
  std::vector<std::string> placed;
  for (int j = 0; j < r.skeleton.num_joints(); ++j) {
    const int a = avatar.mapping.source[j];
    mapping[r.skeleton.joints[j].name] = a >= 0 ? json(avatar.avatar_joint_names[a]) : json(nullptr);
    if (a < 0) placed.push_back(r.skeleton.joints[j].name);
  }
  r.info = {{"skeleton", "the body file's own"},
            {"file", file},
            {"joints", r.skeleton.num_joints()},
            {"file_joints", skin.num_joints()},
            {"mapping", mapping},
            {"placed_between_file_joints", placed},
            {"influences", r.weights.num_influences()},
            {"weights_renormalised_vertices", skin.renormalised_vertices},
            {"weights_averaged_vertices", skin.averaged_vertices},
            {"rigid_vertices", skin.rigid_vertices}};
  return r;
}

Rig rig_body(const TriangleMesh& body, const PipelineConfig& c, const std::filesystem::path& cache_dir, json& timings) {
  const rig::BodyFingerprint fp = rig::body_fingerprint(body);
  // The key covers everything the rig depends on: the body and the skeleton source.
  std::uint64_t key = fnv1a64_bytes(&fp.topology, sizeof fp.topology);
  key = fnv1a64_bytes(&fp.positions, sizeof fp.positions, key);
  if (!c.rig.skeleton.empty()) key = fnv1a64(read_file_to_string(c.rig.skeleton), key);
  const std::filesystem::path dir = cache_dir / ("rig-" + to_hex(key));
  const auto t0 = Clock::now();
  // rig.json is written last: a folder with it is complete. Built under a
  // lock (core/shared_cache.h): the workers of a batch rig each body once.
  Rig r = cached_in_file<Rig>(
      dir / "rig.json",
      [&](const std::filesystem::path& info) {
        Rig cached;
        cached.skeleton = motion::read_skeleton(dir / "skeleton.json");
        cached.weights = rig::load_skin_weights(dir / "weights.bin");
        rig::check_body_matches(cached.weights, body, "the rig cache " + dir.string());
        cached.info = read_json_file(info);
        cached.from_cache = true;
        return cached;
      },
      [&] {
        Rig made;
        if (c.rig.skeleton.empty()) {
          const rig::EmbedResult e = rig::embed_skeleton(body);
          made.skeleton = e.skeleton;
          made.info["embedding_penalty"] = e.penalty;
          made.info["embedding_messages"] = e.messages;
        } else {
          made.skeleton = motion::read_skeleton(c.rig.skeleton);
        }
        timings["embed_ms"] = ms_since(t0);
        const auto t1 = Clock::now();
        rig::BoneHeatReport hr;
        made.weights = rig::bone_heat_weights(body, made.skeleton, {}, &hr);
        timings["weights_ms"] = ms_since(t1);
        made.info["skeleton"] = c.rig.skeleton.empty() ? "embedded" : c.rig.skeleton;
        made.info["joints"] = made.skeleton.num_joints();
        made.info["fallback_vertices"] = made.weights.fallback_vertices.size();
        made.info["influences"] = made.weights.num_influences();
        return made;
      },
      [&](const std::filesystem::path& info, const Rig& made) {
        motion::write_skeleton(dir / "skeleton.json", made.skeleton);
        rig::save_skin_weights(dir / "weights.bin", made.weights);
        write_file_atomically(info, made.info.dump(2) + "\n");
      });
  timings["rig_ms"] = ms_since(t0);
  return r;
}

// ---------------------------------------------------------------- motion


Motion prepare_motion(const PipelineConfig& c, const std::optional<motion::BvhMotion>& source,
                      const motion::Skeleton& skeleton) {
  Motion m;
  if (!source) {
    m.full = motion::generate_walk(skeleton, c.motion.walk);
    m.info["source"] = "generated walk";
  } else {
    const motion::BvhMotion& bvh = *source;
    motion::JointMapping mapping = motion::automatic_joint_mapping(bvh, skeleton);
    if (!c.motion.mapping.empty())
      motion::apply_mapping_overrides(mapping, bvh, skeleton, std::filesystem::path(c.motion.mapping));
    motion::RetargetOptions ro;
    ro.rest_alignment = motion::parse_rest_alignment(c.motion.rest_alignment);
    m.full = motion::retarget(bvh, skeleton, mapping, ro);
    m.info["source"] = c.motion.bvh;
    m.info["mapped_joints"] = mapping.num_mapped();
    m.info["root_scale"] = m.full.root_scale;
    m.info["rest_alignment"] = c.motion.rest_alignment;
    // How position channels below the root were read (detected; bvh.h).
    const int with_positions = motion::count_non_root_joints_with_positions(bvh);
    m.info["non_root_position_channels"] = {
        {"joints", with_positions},
        {"reading", with_positions > 0 ? json(motion::to_string(bvh.non_root_positions)) : json(nullptr)},
        {"detected", with_positions > 0 && c.motion.position_channels == "auto"}};
  }
  check_frame_range(c, m.full.num_frames, c.motion.bvh.empty() ? "the generated walk" : c.motion.bvh);
  const int last = c.motion.last_frame < 0 ? m.full.num_frames - 1 : c.motion.last_frame;
  // Subsample to the requested rate (never upsample): every step-th frame.
  const double source_fps = 1.0 / m.full.frame_time;
  const int step =
      c.motion.step > 0 ? c.motion.step : std::max(1, static_cast<int>(std::lround(source_fps / c.motion.fps)));
  for (int f = c.motion.first_frame; f <= last; f += step) m.frames.push_back(f);
  m.info["source_frames"] = m.full.num_frames;
  m.info["source_fps"] = source_fps;
  m.info["step"] = step;
  m.info["frames"] = m.frames.size();
  m.info["fps"] = source_fps / step;
  return m;
}

// ---------------------------------------------------------------- posing
// ---------------------------------------------------------------- verdicts

GarmentFrameVerdict garment_frame_verdict(const verify::FrameReport& r) {
  GarmentFrameVerdict gv;
  gv.status = verify::to_string(r.status);
  gv.inside_vertices = static_cast<int>(r.inside_vertices.size());
  gv.intersecting_pairs = static_cast<int>(r.intersecting_pairs.size());
  gv.other_violations = static_cast<int>(r.touching_vertices.size() + r.too_close_vertices.size());
  gv.min_clearance = r.clearance.is_computed ? r.clearance.min : std::nan("");
  for (const verify::InsideVertex& v : r.inside_vertices) gv.max_depth = std::max(gv.max_depth, v.depth);
  return gv;
}

// How the untangling of a frame's garment went, in report.json's words
// (empty: it did not run).
std::string untangling_text(const contact::GarmentResponseResult::Untangling& u) {
  if (!u.ran) return "";
  if (u.kept) return "kept";
  return u.dropped_for_motion ? "dropped for the motion" : "not kept";
}

// A garment vertex at a violation of the report: the deepest inside
// vertex, else a corner of the first crossing face, else a touching or too
// close vertex; -1 for a clean report.
int violation_vertex(const verify::FrameReport& r, const TriangleMesh& garment) {
  int v = -1;
  double depth = -1;
  for (const verify::InsideVertex& iv : r.inside_vertices)
    if (iv.depth > depth) v = iv.vertex, depth = iv.depth;
  if (v < 0 && !r.intersecting_pairs.empty()) v = garment.F(r.intersecting_pairs.front()[0], 0);
  if (v < 0 && !r.touching_vertices.empty()) v = r.touching_vertices.front();
  if (v < 0 && !r.too_close_vertices.empty()) v = r.too_close_vertices.front();
  return v;
}

// The body part under a point of the posed body: the strongest joint of
// the body vertex nearest to it (a linear scan: one point per violating
// garment and frame).
std::string body_part_of_vertex(int v, const Rig& rig) {
  if (v < 0 || v >= rig.weights.num_vertices() || rig.weights.joint(v, 0) < 0) return "";
  const motion::SkeletonJoint& j = rig.skeleton.joints[rig.weights.joint(v, 0)];
  return motion::body_part_name(j.role, j.side);
}

std::string body_part_at(const Eigen::Vector3d& p, const MatrixX3dR& V_body, const Rig& rig) {
  int nearest = -1;
  double best = std::numeric_limits<double>::infinity();
  for (int v = 0; v < V_body.rows(); ++v) {
    const double d2 = (V_body.row(v).transpose() - p).squaredNorm();
    if (d2 < best) best = d2, nearest = v;
  }
  return body_part_of_vertex(nearest, rig);
}

// The two parts a self-intersecting face pair of the body joins, by each
// face's first corner ("left forearm against torso").
std::string body_parts_of_pair(const std::array<int, 2>& pair, const MatrixX3iR& F, const Rig& rig) {
  auto part = [&](int face) {
    const std::string p = body_part_of_vertex(F(face, 0), rig);
    return p.empty() ? std::string("unweighted skin") : p;
  };
  return part(pair[0]) + " against " + part(pair[1]);
}

// The final verdict's where: the worst violation's vertex, position and
// body part, and the faces to show red.
void locate_violation(GarmentFrameVerdict& gv, const verify::FrameReport& r, const TriangleMesh& garment,
                      const MatrixX3dR& V_garment, const MatrixX3dR& V_body, const Rig& rig) {
  gv.violation_vertex = violation_vertex(r, garment);
  if (gv.violation_vertex < 0) return;
  gv.violation_position = V_garment.row(gv.violation_vertex).transpose();
  gv.violation_body_part = body_part_at(gv.violation_position, V_body, rig);
  gv.violating_faces = violating_garment_faces(garment, r);
}


// What a rest-pose report found, in words, naming the first elements.
std::string rest_problem_text(const verify::FrameReport& r) {
  if (r.status == verify::FrameStatus::Undecided) return r.reason;
  std::string t = std::to_string(r.inside_vertices.size()) + " vertices inside, " +
                  std::to_string(r.intersecting_pairs.size()) + " faces crossing the body";
  if (!r.inside_vertices.empty()) t += ", e.g. vertex " + std::to_string(r.inside_vertices.front().vertex);
  if (!r.intersecting_pairs.empty())
    t += ", e.g. garment face " + std::to_string(r.intersecting_pairs.front()[0]) + " and body face " +
         std::to_string(r.intersecting_pairs.front()[1]);
  return t;
}

// The rest body's own self-intersections, the first ten pairs named.
json rest_body_json(const std::vector<std::array<int, 2>>& pairs) {
  json named = json::array();
  for (std::size_t i = 0; i < pairs.size() && i < 10; ++i) named.push_back({pairs[i][0], pairs[i][1]});
  json j = {{"self_intersecting_pairs", pairs.size()}, {"first_pairs", named}};
  if (!pairs.empty())
    j["note"] = "the body intersects itself at rest: no posed frame of it is called clean";
  return j;
}

// ---------------------------------------------------------------- pictures

std::vector<render::SceneMesh> scene_of(const TriangleMesh& body, const MatrixX3dR& V_body,
                                        const std::vector<TriangleMesh>& garments,
                                        const std::vector<const MatrixX3dR*>& V_garments,
                                        const std::vector<std::vector<int>>& red_faces) {
  std::vector<render::SceneMesh> scene;
  render::SceneMesh b;
  b.V = V_body;
  b.F = body.F;
  b.colour = render::skin_colour();
  scene.push_back(std::move(b));
  for (std::size_t g = 0; g < garments.size(); ++g) {
    render::SceneMesh m;
    m.V = *V_garments[g];
    m.F = garments[g].F;
    m.colour = render::cloth_colour(static_cast<int>(g));
    if (g < red_faces.size() && !red_faces[g].empty()) render::paint_faces(m, red_faces[g], render::penetration_colour());
    scene.push_back(std::move(m));
  }
  return scene;
}

// ---------------------------------------------------------------- outputs

// A number for a sentence of the report: at most `digits` decimals, no trailing zeros.

// The frame's number and time in the top-left corner of its picture, and
// its verdict when it is not clean (the video and the strip: issue 22).
void label_frame(render::Image& picture, const FrameVerdict& fv) {
  const int scale = std::max(1, picture.height / 180), margin = 2 * scale;
  const std::string text = "frame " + std::to_string(fv.frame) + "  " + short_decimal(fv.time_s, 2) + " s";
  render::draw_label(picture, margin, margin, text, scale, {255, 255, 255}, {40, 40, 40});
  if (fv.is_clean) return;
  const std::string verdict = fv.garments.empty() ? "not verified" : frame_status_text(fv);
  render::draw_label(picture, margin, margin + render::label_size(text, scale)[1], verdict, scale, {255, 255, 255},
                     {200, 0, 0});
}

bool is_output_name(const std::string& name) {
  const std::vector<std::string>& fixed = output_file_names();
  if (std::find(fixed.begin(), fixed.end(), name) != fixed.end()) return true;
  const std::string prefix = "worst_", suffix = ".png";
  if (name.size() <= prefix.size() + suffix.size() || name.rfind(prefix, 0) != 0 ||
      name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0)
    return false;
  const std::string k = name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
  return std::all_of(k.begin(), k.end(), [](unsigned char c) { return std::isdigit(c); });
}

// A plain file name inside the folder (no path that leads elsewhere).
bool is_plain_name(const std::string& name) {
  return !name.empty() && name.find('/') == std::string::npos && name != "." && name != "..";
}

// A name of ours for the file list: a plain name, or frames/<plain> and
// frames/<plain>/<plain> (output.frames).
bool is_listed_name(const std::string& name) {
  if (is_plain_name(name)) return true;
  if (name.rfind("frames/", 0) != 0) return false;
  const std::string rest = name.substr(7);
  const std::size_t slash = rest.find('/');
  if (slash == std::string::npos) return is_plain_name(rest);
  return is_plain_name(rest.substr(0, slash)) && is_plain_name(rest.substr(slash + 1));
}

// The output folder must be a folder, and no input may be a file the run
// writes there (a --config out/config.json rerun would overwrite it).
void check_output_folder(const std::filesystem::path& out_dir, const PipelineConfig& c) {
  std::error_code ec;
  if (std::filesystem::exists(out_dir, ec) && !std::filesystem::is_directory(out_dir, ec))
    throw InvalidInput(out_dir.string() + ": the output folder exists and is not a folder");
  std::vector<std::string> inputs = {c.body.file,   c.motion.bvh,           c.motion.mapping,
                                     c.rig.skeleton, c.rig.mapping, c.refit.template_body};
  for (const GarmentSource& g : c.garments) inputs.push_back(g.file);
  const std::filesystem::path folder = std::filesystem::weakly_canonical(std::filesystem::absolute(out_dir), ec);
  for (const std::string& in : inputs) {
    if (in.empty()) continue;
    const std::filesystem::path p = std::filesystem::weakly_canonical(std::filesystem::absolute(in), ec);
    if (p.parent_path() == folder && is_output_name(p.filename().string()))
      throw InvalidInput(in + " is an input, and the run writes a file of that name into " + out_dir.string() +
                         ": choose another output folder; inputs are never overwritten");
    // output.frames writes into frames/ (and one folder below it).
    const std::string rel = p.lexically_relative(folder).generic_string();
    if (c.output.frames != "off" && rel.rfind("frames/", 0) == 0)
      throw InvalidInput(in + " is an input inside " + (out_dir / "frames").string() +
                         ", where output.frames writes: choose another output folder; inputs are never overwritten");
  }
}

// What an earlier run wrote into the folder: the files its report.json
// lists under "outputs", so that what this run does not write again is
// removed instead of being shown beside the new report. A report of a
// version that listed nothing: the files with names of ours.
std::vector<std::string> earlier_outputs(const std::filesystem::path& out_dir) {
  std::vector<std::string> names;
  std::error_code ec;
  const std::filesystem::path report = out_dir / "report.json";
  if (!std::filesystem::is_regular_file(report, ec)) return names;
  try {
    const json j = read_json_file(report);
    if (j.contains("outputs") && j.at("outputs").is_array()) {
      for (const json& n : j.at("outputs"))
        if (n.is_string() && is_listed_name(n.get<std::string>())) names.push_back(n.get<std::string>());
    } else if (j.contains("verdict") && j.contains("frames")) {
      for (const auto& e : std::filesystem::directory_iterator(out_dir, ec))
        if (e.is_regular_file(ec) && is_output_name(e.path().filename().string()))
          names.push_back(e.path().filename().string());
    }
  } catch (const Error&) {
    // Not a report of ours: nothing in the folder is taken for ours.
  }
  return names;
}

void remove_stale_outputs(const std::filesystem::path& out_dir, const std::vector<std::string>& earlier,
                          const std::vector<std::string>& written) {
  const std::set<std::string> now(written.begin(), written.end());
  for (const std::string& name : earlier) {
    if (now.count(name)) continue;
    std::error_code ec;
    if (std::filesystem::is_regular_file(out_dir / name, ec)) std::filesystem::remove(out_dir / name, ec);
  }
}

}  // namespace

// ---------------------------------------------------------------- parameters

json reported_body_parameters(const PipelineConfig& c, const TriangleMesh& template_body, const TriangleMesh* body) {
  if (c.body.file.empty())
    return {{"template", parameters_to_json(c.body.mannequin)},
            {"body", c.reshape ? parameters_to_json(*c.reshape) : json(nullptr)},
            {"source", "the generated mannequin's parameters"}};
  const std::optional<reshape::MeasureDefinition> d =
      reshape::recognise_template(template_body.num_vertices(), template_body.num_faces());
  auto nothing = [](const std::string& why) {
    return json{{"template", nullptr}, {"body", nullptr}, {"source", "not measured: " + why}};
  };
  if (!d) return nothing("the body's template is not known");
  // A body is recognised by its counts alone; a mesh of those counts that
  // is not the template (open, reordered, in other units) is not measured.
  // The seven values, or the reason they are not given.
  reshape::ParameterVector worn_values;  // of the body worn: the last one measured
  auto measure = [&](const TriangleMesh& mesh, json& values) -> std::string {
    reshape::BodyMeasurements m;
    try {
      m = reshape::measure_body(mesh, *d);
    } catch (const Error& e) {
      return std::string("the tape measure refused the body (") + e.what() + ")";
    }
    if (!m.values.allFinite() || !(m.values[0] >= 0.5 && m.values[0] <= 2.6))
      return "its vertex and face counts are template " + d->name + "'s, but its measured height is not a person's";
    values = json::object();
    for (int i = 0; i < reshape::kNumParameters; ++i) values[reshape::parameter_names()[i]] = m.values[i];
    worn_values = m.values;
    return "";
  };
  json measured, measured_body = nullptr;
  if (const std::string why = measure(template_body, measured); !why.empty()) return nothing(why);
  if (body)
    if (const std::string why = measure(*body, measured_body); !why.empty()) return nothing(why);
  return {{"template", measured},
          {"body", measured_body},
          {"survey_deviation", survey_deviation_to_json(reshape::survey_deviation(worn_values))},
          {"source", body ? "measured on the refit template and the body file (template " + d->name + ")"
                          : "measured on the body file (template " + d->name + ")"}};
}

json survey_deviation_to_json(const reshape::SurveyDeviation& d) {
  return {{"mahalanobis", std::isfinite(d.mahalanobis) ? json(d.mahalanobis) : json(nullptr)},
          {"parameter", reshape::parameter_names()[d.parameter]},
          {"value", d.value},
          {"expected", d.expected},
          {"conditional_z", d.z},
          {"beyond_people", d.beyond_people()},
          {"limit", reshape::kNotAPersonMahalanobis},
          {"sentence", d.sentence()}};
}

std::string not_a_person_warning(const std::string& body, const std::string& sentence) {
  return body + " does not have a person's shape: " + sentence + " (the largest of 2,000 survey adults is 4.8)";
}

const std::vector<std::string>& output_file_names() {
  static const std::vector<std::string> names = {"config.json",   "report.json",   "timings.json", "report.html",
                                                 "animation.glb", "animation.mp4", "rest.png",     "strip.png",
                                                 "viewer.bin"};
  return names;
}

// ---------------------------------------------------------------- contact

// A verified frame's verdicts and contact step (docs/contact.md): the raw
// verdict (skin, deform, verify), then with rig.contact the body's
// self-contact and the garments deformed again on it, then with
// verify.contact_response each garment's response; the final verdict of
// the positions left in the poser, whose corrections it stores for replay.
class ContactStep {
 public:
  ContactStep(const PipelineConfig& c, const TriangleMesh& body, const std::vector<TriangleMesh>& garments,
              const verify::VerifyOptions& vo, std::vector<std::unique_ptr<verify::SequenceVerifier>>& verifiers)
      : body_(body), garments_(garments), compute_clearance_(vo.compute_clearance), verifiers_(verifiers),
        posed_body_(body) {
    if (c.rig.contact == "resolve") {
      contact::BodyContactOptions o;
      o.gap = c.rig.contact_gap;
      body_contact_.emplace(body, o);
    }
    if (c.verify.contact_response == "on") {
      contact::GarmentResponseOptions o;
      o.clearance = c.verify.response_clearance;
      o.untangle_passes = c.verify.response_untangle_passes;
      // The rounds need the exact verdict only; the positions returned are
      // verified with the statistics.
      verify::VerifyOptions rounds = vo;
      rounds.compute_clearance = false;
      rounds.check_body_self_intersections = false;
      for (const TriangleMesh& g : garments) {
        responders_.push_back(std::make_unique<contact::GarmentContactResponder>(g, o));
        round_verifiers_.push_back(std::make_unique<verify::SequenceVerifier>(body, g, rounds));
      }
    }
  }

  bool is_on() const { return body_contact_.has_value() || !responders_.empty(); }

  /// The response keeps an untangled garment only where the motion from
  /// the previous frame stays proven clean (`intervals` outlives the step).
  void judge_motion_with(const internal::IntervalProof& intervals) { intervals_ = &intervals; }

  std::vector<std::array<int, 2>> rest_body_pairs() const {
    return body_contact_ ? body_contact_->rest_pairs() : validate::self_intersecting_face_pairs(body_);
  }

  /// The frame the poser holds (skinned and deformed): fills fv's raw
  /// verdict, body contact and responses, leaves the final positions in
  /// the poser, and returns their reports.
  std::vector<verify::FrameReport> run(Poser& poser, int source_frame, FrameVerdict& fv) {
    const std::size_t n = garments_.size();
    auto tv = Clock::now();
    std::vector<verify::FrameReport> reports;
    for (std::size_t g = 0; g < n; ++g) reports.push_back(start_verifier(g).verify(poser.body(), poser.garment(g)));
    verify_ms += ms_since(tv);
    fv.is_raw_clean = true;
    for (const verify::FrameReport& r : reports) {
      fv.raw_garments.push_back(garment_frame_verdict(r));
      fv.is_raw_clean = fv.is_raw_clean && r.status == verify::FrameStatus::Clean;
    }
    FrameCorrection correction;
    correction.garments.resize(n);
    const MatrixX3dR skinned = body_contact_ ? poser.body() : MatrixX3dR();
    const std::string body_left = resolve_body(poser, fv, correction, reports);
    if (!responders_.empty()) {
      std::vector<contact::GarmentContactResponder::Carried> carried;  // into this frame, for a second try
      for (const auto& r : responders_) carried.push_back(r->carried_correction());
      respond_all(poser, body_left, fv, correction, reports);
      if (body_contact_ && any_violation(reports))
        widen_and_respond_again(poser, skinned, body_left, carried, fv, correction, reports);
    }
    for (const auto& [v, d] : correction.body)
      fv.body_contact.max_total_displacement = std::max(fv.body_contact.max_total_displacement, d.norm());
    if (!correction.body.empty() ||
        std::any_of(correction.garments.begin(), correction.garments.end(), [](const auto& d) { return !d.empty(); }))
      poser.store(source_frame, std::move(correction));
    return reports;
  }

  double verify_ms = 0, body_contact_ms = 0, response_ms = 0;

 private:
  // With the response on, the verdicts before it need no clearance
  // statistics (the positions written are verified with them at the end).
  verify::SequenceVerifier& start_verifier(std::size_t g) {
    return responders_.empty() ? *verifiers_[g] : *round_verifiers_[g];
  }

  // The body's self-contact; the garments deformed again and verified when
  // it moved. Returns what it could not resolve, in words (empty: free).
  std::string resolve_body(Poser& poser, FrameVerdict& fv, FrameCorrection& correction,
                           std::vector<verify::FrameReport>& reports) {
    if (!body_contact_) return "";
    const auto tp = Clock::now();
    MatrixX3dR V = poser.body();
    const contact::BodyContactResult bc = body_contact_->resolve(V);
    fv.body_contact = BodyContactSummary{};
    fv.body_contact.pairs_before = bc.pairs_before;
    fv.body_contact.pairs_after = bc.pairs_after;
    fv.body_contact.contact_vertices = bc.contact_vertices;
    fv.body_contact.moved_vertices = bc.moved_vertices;
    fv.body_contact.max_displacement = bc.max_displacement;
    fv.body_contact.most_displaced_vertex = bc.most_displaced_vertex;
    fv.body_contact.volume_change = bc.volume_change;
    std::string left;
    if (!bc.is_proven_free) fv.body_contact.first_pair_left = bc.remaining_pairs.front();
    if (!bc.is_proven_free)
      left = "the body intersects itself at " + std::to_string(bc.pairs_after) + " face pairs (e.g. faces " +
             std::to_string(bc.remaining_pairs.front()[0]) + " and " + std::to_string(bc.remaining_pairs.front()[1]) +
             ")";
    if (bc.moved_vertices > 0) {
      correction.body = sparse_difference(V, poser.body());
      poser.body() = V;
      poser.deform();
    }
    body_contact_ms += ms_since(tp);
    if (bc.moved_vertices > 0) {
      const auto tv = Clock::now();
      for (std::size_t g = 0; g < garments_.size(); ++g)
        reports[g] = start_verifier(g).verify(poser.body(), poser.garment(g));
      verify_ms += ms_since(tv);
    }
    return left;
  }

  static bool any_violation(const std::vector<verify::FrameReport>& reports) {
    return std::any_of(reports.begin(), reports.end(), [](const verify::FrameReport& r) {
      return r.status == verify::FrameStatus::Penetrating || r.status == verify::FrameStatus::TooClose;
    });
  }

  // Over the garments; an undecided one ranks the frame after every decided state.
  static long long violations(const std::vector<verify::FrameReport>& reports) {
    long long k = 0;
    for (const verify::FrameReport& r : reports) {
      if (r.status == verify::FrameStatus::Undecided) return verify::violation_count(r);
      k += verify::violation_count(r);
    }
    return k;
  }

  void respond_all(Poser& poser, const std::string& body_left, FrameVerdict& fv, FrameCorrection& correction,
                   std::vector<verify::FrameReport>& reports) {
    const auto tp = Clock::now();
    posed_body_.V = poser.body();
    for (std::size_t g = 0; g < garments_.size(); ++g) respond(poser, g, body_left, fv, correction, reports[g]);
    response_ms += ms_since(tp);
  }

  // A garment the response could not make clean is often caught where two
  // parts nearly touch without intersecting (an arm a few millimetres from
  // the torso: no room for the cloth). The body's gaps near what is left
  // are widened to rig.contact_gap (contact::BodyContactResolver::widen_gaps),
  // the garments deformed again and responded to again from the same
  // carried correction; the second try is kept only when it leaves fewer
  // violations, so the frame never ends worse than the first try.
  void widen_and_respond_again(Poser& poser, const MatrixX3dR& skinned, const std::string& body_left,
                               const std::vector<contact::GarmentContactResponder::Carried>& carried,
                               FrameVerdict& fv,
                               FrameCorrection& correction, std::vector<verify::FrameReport>& reports) {
    std::vector<Eigen::Vector3d> near;
    for (std::size_t g = 0; g < garments_.size(); ++g) {
      const verify::FrameReport& r = reports[g];
      for (const auto& pr : r.intersecting_pairs)
        for (int k = 0; k < 3; ++k) near.push_back(poser.garment(g).row(garments_[g].F(pr[0], k)).transpose());
      for (const verify::InsideVertex& iv : r.inside_vertices) near.push_back(iv.position);
      for (int v : r.touching_vertices) near.push_back(poser.garment(g).row(v).transpose());
      for (int v : r.too_close_vertices) near.push_back(poser.garment(g).row(v).transpose());
    }
    const auto tb = Clock::now();
    MatrixX3dR V = poser.body();
    const contact::BodyContactResult w = body_contact_->widen_gaps(V, near);
    body_contact_ms += ms_since(tb);
    if (w.moved_vertices == 0) return;
    // The first try, kept to go back to.
    const MatrixX3dR first_body = poser.body();
    std::vector<MatrixX3dR> first_garments;
    std::vector<contact::GarmentContactResponder::Carried> first_carried;
    for (std::size_t g = 0; g < garments_.size(); ++g) {
      first_garments.push_back(poser.garment(g));
      first_carried.push_back(responders_[g]->carried_correction());
      responders_[g]->restore_carried_correction(carried[g]);
    }
    const std::vector<GarmentResponseSummary> first_responses = fv.responses;
    const FrameCorrection first_correction = correction;
    const std::vector<verify::FrameReport> first_reports = reports;
    poser.body() = V;
    poser.deform();
    const auto tv = Clock::now();
    for (std::size_t g = 0; g < garments_.size(); ++g)
      reports[g] = start_verifier(g).verify(poser.body(), poser.garment(g));
    verify_ms += ms_since(tv);
    fv.responses.clear();
    respond_all(poser, body_left, fv, correction, reports);
    if (violations(reports) < violations(first_reports)) {
      correction.body = sparse_difference(poser.body(), skinned);
      fv.body_contact.gap_widened_vertices = w.contact_vertices;
      fv.body_contact.max_gap_widening = w.max_displacement;
      return;
    }
    poser.body() = first_body;
    posed_body_.V = first_body;
    for (std::size_t g = 0; g < garments_.size(); ++g) {
      poser.garment(g) = first_garments[g];
      responders_[g]->restore_carried_correction(std::move(first_carried[g]));
    }
    fv.responses = first_responses;
    correction = first_correction;
    reports = first_reports;
  }

  void respond(Poser& poser, std::size_t g, const std::string& body_left, FrameVerdict& fv,
               FrameCorrection& correction, verify::FrameReport& report) {
    MatrixX3dR V;
    std::function<bool(const MatrixX3dR&)> motion_is_clean;
    if (intervals_)
      motion_is_clean = [&](const MatrixX3dR& X) { return intervals_->interval_is_clean(g, posed_body_.V, X); };
    const contact::GarmentResponseResult gr = responders_[g]->respond(
        posed_body_, poser.garment(g), report, *round_verifiers_[g], *verifiers_[g], V, motion_is_clean);
    correction.garments[g] = sparse_difference(V, poser.garment(g));
    poser.garment(g) = V;
    report = gr.report;
    // Returned as it came (no correction): its report is the start
    // verifier's; the final one carries the statistics.
    if (compute_clearance_ && !report.clearance.is_computed && report.status != verify::FrameStatus::Undecided) {
      const verify::FrameStatus before = report.status;
      report = verifiers_[g]->verify(poser.body(), V);
      TRYON_ASSERT(report.status == before, "the two verifiers disagree on a frame");
    }
    std::string reason = gr.reason;
    if (!reason.empty() && !body_left.empty()) reason += "; " + body_left;
    fv.responses.push_back({gr.rounds, gr.pushed_vertices, gr.moved_vertices, gr.max_correction, gr.mean_correction,
                            gr.max_correction_change, gr.ease_change_median, gr.ease_change_max, reason,
                            violation_vertex(report, garments_[g]), gr.self_intersections_made,
                            gr.untangling.ran ? gr.untangling.pairs_before : gr.self_intersections_made,
                            gr.untangling.kept ? gr.untangling.moved_vertices : 0, untangling_text(gr.untangling)});
  }

  const TriangleMesh& body_;
  const std::vector<TriangleMesh>& garments_;
  bool compute_clearance_;
  std::vector<std::unique_ptr<verify::SequenceVerifier>>& verifiers_;
  std::vector<std::unique_ptr<verify::SequenceVerifier>> round_verifiers_;
  std::optional<contact::BodyContactResolver> body_contact_;
  std::vector<std::unique_ptr<contact::GarmentContactResponder>> responders_;
  TriangleMesh posed_body_;
  const internal::IntervalProof* intervals_ = nullptr;
};

// ---------------------------------------------------------------- frame export

// output.frames: each chosen frame's meshes as verified, in the layout
// `tryon verify --frames` reads (body_<k>, garment_<k> beside rest_body and
// rest_garment; one folder per garment when there are several).
class FrameExporter {
 public:
  /// Refuses (before any frame is made) a listed frame that the run does
  /// not verify: every frame, or with verify.every_frame false the first
  /// and the last of num_frames.
  FrameExporter(const PipelineConfig& c, const std::filesystem::path& out_dir, const TriangleMesh& body,
                const std::vector<TriangleMesh>& garments, const std::vector<std::string>& names, int num_frames,
                std::vector<std::string>& written)
      : ext_(c.output.frames), list_(c.output.frame_list.begin(), c.output.frame_list.end()), out_dir_(out_dir),
        written_(written) {
    if (ext_ == "off") return;
    body_ = body;
    garments_ = garments;
    for (int k : list_)
      if (k >= num_frames || !(c.verify.every_frame || k == 0 || k == num_frames - 1))
        throw InvalidInput("/output/frame_list: frame " + std::to_string(k) + " is not a verified frame of this run (" +
                           std::to_string(num_frames) + " frames" +
                           (c.verify.every_frame ? "" : "; verify.every_frame is false: only the first and the last") +
                           ")");
    for (std::size_t g = 0; g < garments.size(); ++g) {
      std::string folder = "frames";
      if (garments.size() > 1) {
        std::string safe;
        for (char ch : names[g]) safe += std::isalnum(static_cast<unsigned char>(ch)) || ch == '-' ? ch : '_';
        folder += "/" + std::to_string(g) + "_" + safe;
      }
      folders_.push_back(folder);
      std::filesystem::create_directories(out_dir_ / folder);
      write(folder + "/rest_body", body);
      write(folder + "/rest_garment", garments[g]);
    }
  }
  bool is_on() const { return ext_ != "off"; }
  bool wants(int k) const { return is_on() && (list_.empty() || list_.count(k) > 0); }
  /// Frame k as the poser holds it (the positions verified).
  void write_frame(int k, Poser& poser) {
    body_.V = poser.body();
    for (std::size_t g = 0; g < folders_.size(); ++g) {
      garments_[g].V = poser.garment(g);
      write(folders_[g] + "/body_" + std::to_string(k), body_);
      write(folders_[g] + "/garment_" + std::to_string(k), garments_[g]);
    }
  }  /// A penetrating interval's meshes at its first contact, beside the
  /// frames: contacts/body_<from>-<to> and contacts/garment_<from>-<to> (a
  /// folder `tryon verify --frames` reads as frames of its own).
  void write_contact(const internal::ContactSubFrame& sub) {
    body_.V = sub.body;
    const std::string key = std::to_string(sub.from) + "-" + std::to_string(sub.to);
    for (std::size_t g = 0; g < folders_.size(); ++g) {
      std::filesystem::create_directories(out_dir_ / folders_[g] / "contacts");
      garments_[g].V = sub.garments[g];
      write(folders_[g] + "/contacts/body_" + key, body_);
      write(folders_[g] + "/contacts/garment_" + key, garments_[g]);
    }
  }

 private:
  void write(const std::string& stem, const TriangleMesh& mesh) {
    const std::string name = stem + "." + ext_;
    io::write_mesh(out_dir_ / name, mesh);
    written_.push_back(name);
  }
  std::string ext_;
  std::set<int> list_;
  std::filesystem::path out_dir_;
  std::vector<std::string> folders_;
  std::vector<std::string>& written_;
  TriangleMesh body_;  // the faces to write with each frame's positions
  std::vector<TriangleMesh> garments_;
};

// ---------------------------------------------------------------- the run

AnimationResult run_animation(const PipelineConfig& config, const std::filesystem::path& out_dir,
                              const ProgressCallback& progress, const AnimateOptions& options) {
  check_pipeline_inputs(config);
  check_pipeline_config(config);
  // Absolute file names: the written config.json must name the same files wherever it is read.
  const PipelineConfig c = with_absolute_paths(config);
  check_output_folder(out_dir, c);
  const std::vector<std::string> earlier = earlier_outputs(out_dir);
  const auto t_total = Clock::now();
  AnimationResult result;
  json timings = json::object();
  json& report = result.report;
  report["title"] = "tryon animate: " + std::string(c.body.file.empty() ? "generated mannequin" : c.body.file) +
                    ", " + std::to_string(c.garments.size()) + " garment(s), " +
                    (c.motion.bvh.empty() ? std::string("generated walk") : c.motion.bvh);
  report["config"] = config_to_json(c);

  // Inputs, reshape.
  report_progress(progress, "inputs", 0, 0);
  auto t = Clock::now();
  Inputs in = prepare_inputs(c, options.template_cache);
  timings["inputs_ms"] = ms_since(t);
  // Every input is read and checked: from here on the folder fills up.
  std::filesystem::create_directories(out_dir);
  report["inputs"] = {{"files", in.files},
                      {"body", {{"vertices", in.body.num_vertices()}, {"faces", in.body.num_faces()},
                                {"source", c.body.file.empty() ? "generated mannequin" : c.body.file},
                                {"reshaped", in.is_reshaped}}},
                      {"garments", json::array()}};
  for (std::size_t g = 0; g < in.garments.size(); ++g)
    report["inputs"]["garments"].push_back({{"name", in.garment_names[g]},
                                            {"vertices", in.garments[g].num_vertices()},
                                            {"faces", in.garments[g].num_faces()}});
  report["parameters"] =
      reported_body_parameters(c, in.template_body, c.refit.template_body.empty() ? nullptr : &in.body);
  // A body file far from every survey adult (a forced reshape, a modelling
  // mistake) is said before any work, as `tryon refit` does.
  if (const json* dev = report["parameters"].contains("survey_deviation") ? &report["parameters"]["survey_deviation"]
                                                                          : nullptr;
      dev && options.warn && dev->at("beyond_people").get<bool>())
    options.warn(not_a_person_warning(c.refit.template_body.empty()
                                          ? c.body.file
                                          : c.body.file + " (refitted from " + c.refit.template_body + ")",
                                      dev->at("sentence").get<std::string>()) +
                 "; a garment may not fit it without penetration");

  // Refit (cached with the rig: a batch refits each body and garment once).
  const std::filesystem::path cache = options.cache_dir.empty() ? out_dir / "cache" : options.cache_dir;
  std::vector<TriangleMesh> garments = in.garments;
  report["fit"] = json::array();
  int refits_from_cache = 0;
  if (c.refit.enabled) {
    t = Clock::now();
    refit::RefitOptions ro;
    ro.min_clearance = c.refit.min_clearance;
    for (std::size_t g = 0; g < garments.size(); ++g) {
      report_progress(progress, "refit", static_cast<int>(g), static_cast<int>(garments.size()));
      internal::GarmentRefit r = internal::refit_with_cache(in.template_body, in.body, in.garments[g], ro, cache);
      garments[g] = std::move(r.garment);
      if (options.warn)
        for (const std::string& why : r.worse_than_input)
          options.warn("refit of garment " + in.garment_names[g] + " is worse than its input: " + why);
      r.fit["garment"] = in.garment_names[g];
      report["fit"].push_back(std::move(r.fit));
      refits_from_cache += r.from_cache;
    }
    report_progress(progress, "refit", static_cast<int>(garments.size()), static_cast<int>(garments.size()));
    timings["refit_ms"] = ms_since(t);
    timings["refits_from_cache"] = refits_from_cache;  // how the run went, not what it found
  }

  // Rig.
  report_progress(progress, "rig", 0, 0);
  const Rig rig = in.avatar ? own_rig(*in.avatar, in.body_skin, c.body.file) : rig_body(in.body, c, cache, timings);
  report["rig"] = rig.info;
  timings["rig_from_cache"] = rig.from_cache;  // how the run went, not what it found

  // Bind.
  report_progress(progress, "bind", 0, 0);
  t = Clock::now();
  std::vector<bind::GarmentBinding> bindings;
  bind::BindOptions bo;
  bo.max_triangles = c.bind.max_triangles;
  bo.max_distance = c.bind.max_distance;
  report["bind"] = json::array();
  int bindings_from_cache = 0;
  for (std::size_t g = 0; g < garments.size(); ++g) {
    internal::GarmentBind b = internal::bind_with_cache(in.body, garments[g], bo, cache);
    bindings.push_back(std::move(b.binding));
    report["bind"].push_back({{"garment", in.garment_names[g]},
                              {"terms", b.terms},
                              {"fell_back_to_nearest", b.fell_back_to_nearest}});
    bindings_from_cache += b.from_cache;
  }
  timings["bind_ms"] = ms_since(t);
  timings["bindings_from_cache"] = bindings_from_cache;  // how the run went, not what it found

  // Motion.
  report_progress(progress, "motion", 0, 0);
  t = Clock::now();
  const Motion mo = prepare_motion(c, in.bvh, rig.skeleton);
  timings["motion_ms"] = ms_since(t);
  report["motion"] = mo.info;

  // Frames: skin, deform, verify; then, with contact on, the body's
  // self-contact, the garments deformed again, and their contact response.
  verify::VerifyOptions vo;
  vo.clearance_threshold = c.verify.clearance_threshold;
  vo.allow_contact = c.verify.allow_contact;
  vo.compute_clearance = c.verify.compute_clearance;
  vo.check_body_self_intersections = c.verify.check_body_self_intersections;
  std::vector<std::unique_ptr<verify::SequenceVerifier>> verifiers;
  for (const TriangleMesh& g : garments) verifiers.push_back(std::make_unique<verify::SequenceVerifier>(in.body, g, vo));
  Poser poser(in.body, rig, bindings, c.rig.skinning == "dqs");
  const int num_frames = static_cast<int>(mo.frames.size());
  double skin_ms = 0, deform_ms = 0;
  ContactStep contact_step(c, in.body, garments, vo, verifiers);
  // Rest pose first: the verdict the refit promised, on the rigged body.
  std::vector<verify::FrameReport> rest_reports;
  for (std::size_t g = 0; g < garments.size(); ++g) {
    rest_reports.push_back(verifiers[g]->verify(in.body.V, garments[g].V));
    if (options.observer) options.observer(-1, g, rest_reports.back());
  }
  // "All clean" covers the rest pose too: a garment that penetrates at rest fails.
  result.all_clean = true;
  auto tally = [&](verify::FrameStatus s) {
    result.all_clean = result.all_clean && s == verify::FrameStatus::Clean;
    result.any_violation = result.any_violation || s == verify::FrameStatus::Penetrating || s == verify::FrameStatus::TooClose;
    result.any_undecided = result.any_undecided || s == verify::FrameStatus::Undecided;
  };
  for (const verify::FrameReport& r : rest_reports) tally(r.status);
  // A body that intersects itself at rest is bad input, named before the
  // frame loop: its posed frames rest on it, so none of them is clean.
  const std::vector<std::array<int, 2>> rest_body_pairs = contact_step.rest_body_pairs();
  report["rest_body"] = rest_body_json(rest_body_pairs);
  if (!rest_body_pairs.empty()) {
    result.all_clean = false;
    result.any_undecided = true;
    if (options.warn)
      options.warn("the body intersects itself at rest at " + std::to_string(rest_body_pairs.size()) +
                   " face pairs (e.g. faces " + std::to_string(rest_body_pairs.front()[0]) + " and " +
                   std::to_string(rest_body_pairs.front()[1]) + "): no frame of this run is called clean");
  }
  for (std::size_t g = 0; g < garments.size() && options.warn; ++g)
    if (rest_reports[g].status != verify::FrameStatus::Clean)
      options.warn("garment " + in.garment_names[g] + " is " + verify::to_string(rest_reports[g].status) +
                   " at rest" + (c.refit.enabled ? ", after the refit" : " (no refit)") + " (" +
                   rest_problem_text(rest_reports[g]) +
                   "): the run is not clean whatever its frames");
  FrameExporter exporter(c, out_dir, in.body, garments, in.garment_names, num_frames, result.written);
  internal::IntervalProof intervals(c, in.body, garments);
  contact_step.judge_motion_with(intervals);
  for (int k = 0; k < num_frames; ++k) {
    report_progress(progress, "frames", k, num_frames);
    auto tp = Clock::now();
    poser.skin(mo.full, mo.frames[k]);
    skin_ms += ms_since(tp);
    tp = Clock::now();
    poser.deform();
    deform_ms += ms_since(tp);
    FrameVerdict fv;
    fv.frame = k;
    fv.source_frame = mo.frames[k];
    fv.time_s = (mo.frames[k] - mo.frames[0]) * mo.full.frame_time;
    fv.is_clean = false;  // until proven
    if (c.verify.every_frame || k == 0 || k == num_frames - 1) {
      const std::vector<verify::FrameReport> reports = contact_step.run(poser, mo.frames[k], fv);
      if (fv.body_contact.first_pair_left[0] >= 0)
        fv.body_contact.parts_left = body_parts_of_pair(fv.body_contact.first_pair_left, in.body.F, rig);
      fv.is_clean = true;
      for (std::size_t g = 0; g < garments.size(); ++g) {
        const verify::FrameReport& r = reports[g];
        if (options.observer) options.observer(mo.frames[k], g, r);
        fv.garments.push_back(garment_frame_verdict(r));
        locate_violation(fv.garments.back(), r, garments[g], poser.garment(g), poser.body(), rig);
        fv.is_clean = fv.is_clean && r.status == verify::FrameStatus::Clean;
        fv.is_undecided = fv.is_undecided || r.status == verify::FrameStatus::Undecided;
        tally(r.status);
      }
      fv.is_unresolved = contact_step.is_on() && !fv.is_clean;
      if (exporter.wants(k)) exporter.write_frame(k, poser);
      std::vector<const MatrixX3dR*> final_garments;
      for (std::size_t g = 0; g < garments.size(); ++g) final_garments.push_back(&poser.garment(g));
      if (const auto sub = intervals.after_frame(k, poser.body(), final_garments, reports, exporter.is_on()))
        exporter.write_contact(*sub);
    }
    result.frames.push_back(fv);
  }
  report_progress(progress, "frames", num_frames, num_frames);
  timings["skinning_ms"] = skin_ms;
  timings["deformation_ms"] = deform_ms;
  timings["verification_ms"] = contact_step.verify_ms;
  timings["body_contact_ms"] = contact_step.body_contact_ms;
  timings["contact_response_ms"] = contact_step.response_ms;
  timings["continuous_proof_ms"] = intervals.elapsed_ms();
  timings["continuous_proof_interval_ms"] = intervals.times_json();
  timings["frames"] = num_frames;
  // An interval proven penetrating (or undecided) fails the run like a frame;
  // unchecked intervals are reported, never counted clean.
  if (intervals.any_penetrating()) result.all_clean = false, result.any_violation = true;
  if (intervals.any_undecided()) result.all_clean = false, result.any_undecided = true;

  // The verdict, per frame (totals over the garments, the plots of the
  // report) and overall; the raw verdict beside it with what contact did.
  const bool contact_on = contact_step.is_on();
  json rest = json::array();
  for (std::size_t g = 0; g < garments.size(); ++g)
    rest.push_back({{"garment", in.garment_names[g]},
                    {"status", verify::to_string(rest_reports[g].status)},
                    {"inside_vertices", rest_reports[g].inside_vertices.size()},
                    {"intersecting_pairs", rest_reports[g].intersecting_pairs.size()},
                    {"min_clearance_m", rest_reports[g].clearance.is_computed ? json(rest_reports[g].clearance.min)
                                                                              : json(nullptr)}});
  for (std::size_t g = 0; g < garments.size(); ++g)
    if (rest_reports[g].status != verify::FrameStatus::Clean) rest[g]["problem"] = rest_problem_text(rest_reports[g]);
  report["verdict"] = internal::frames_verdict_json(result.frames, result.all_clean, contact_on, c);
  report["verdict"]["rest_pose"] = rest;
  report["verdict"]["intervals"] = intervals.verdict_json();
  report["frames"] = internal::frame_records_json(result.frames, in.garment_names, contact_on, c.rig.contact == "resolve");
  report["intervals"] = intervals.records_json(in.garment_names);

  // Worst frames: the worst frame of each of the worst events (runs of
  // violating frames, frame_events.h), so that no two show one event.
  const std::vector<internal::ViolationEvent> events = internal::violation_events(result.frames, in.garment_names, false);
  report["events"] = internal::events_to_json(events, result.frames);
  if (contact_on)
    report["raw_events"] = internal::events_to_json(internal::violation_events(result.frames, in.garment_names, true),
                                                    result.frames);
  std::vector<int> worst, worst_event;
  for (int e : internal::events_by_severity(events))
    if (static_cast<int>(worst.size()) < c.output.worst_frames) {
      worst.push_back(events[e].worst_frame);
      worst_event.push_back(e);
    }

  // Pictures.
  t = Clock::now();
  render::RenderOptions rop;
  rop.width = c.output.width;
  rop.height = c.output.height;
  const render::Renderer renderer(rop);
  const double aspect = static_cast<double>(rop.width) / rop.height;
  render::CameraFit fit;
  fit.view = render::View::ThreeQuarter;
  json images = json::array();
  auto add_image = [&](const std::string& file, const std::string& caption) {
    images.push_back({{"image", file}, {"caption", caption}});
    result.written.push_back(file);
  };
  const bool pictures = c.output.pictures;
  if (pictures) {
    std::vector<const MatrixX3dR*> Vg;
    std::vector<std::vector<int>> red;
    for (std::size_t g = 0; g < garments.size(); ++g) {
      Vg.push_back(&garments[g].V);
      red.push_back(violating_garment_faces(garments[g], rest_reports[g]));
    }
    const auto scene = scene_of(in.body, in.body.V, garments, Vg, red);
    render::write_png(out_dir / "rest.png",
                      renderer.render(scene, render::fit_camera(render::bounding_box(scene), aspect, fit)));
    add_image("rest.png", "rest pose after refitting (violations in red)");
  }
  // One camera for the strip and the video, fitted to every frame shown.
  auto frames_for = [&](int count) {
    std::vector<int> ks;
    for (int i = 0; i < count && num_frames > 0; ++i) {
      const int k = count == 1 ? 0 : static_cast<int>(std::lround(static_cast<double>(i) * (num_frames - 1) / (count - 1)));
      if (ks.empty() || ks.back() != k) ks.push_back(k);
    }
    return ks;
  };
  auto render_frames = [&](const std::vector<int>& ks, const render::RenderOptions& ro, const std::string& stage) {
    const render::Renderer r(ro);
    Eigen::AlignedBox3d box;
    for (int k : ks) {
      poser.pose(mo.full, mo.frames[k]);
      box.extend(Eigen::AlignedBox3d(poser.body().colwise().minCoeff().transpose(),
                                     poser.body().colwise().maxCoeff().transpose()));
      for (std::size_t g = 0; g < garments.size(); ++g)
        box.extend(Eigen::AlignedBox3d(poser.garment(g).colwise().minCoeff().transpose(),
                                       poser.garment(g).colwise().maxCoeff().transpose()));
    }
    const render::Camera camera = render::fit_camera(box, static_cast<double>(ro.width) / ro.height, fit);
    std::vector<render::Image> pictures;
    for (std::size_t i = 0; i < ks.size(); ++i) {
      report_progress(progress, stage, static_cast<int>(i), static_cast<int>(ks.size()));
      poser.pose(mo.full, mo.frames[ks[i]]);
      std::vector<const MatrixX3dR*> Vg;
      std::vector<std::vector<int>> red;
      for (std::size_t g = 0; g < garments.size(); ++g) Vg.push_back(&poser.garment(g));
      for (const GarmentFrameVerdict& gv : result.frames[ks[i]].garments) red.push_back(gv.violating_faces);
      pictures.push_back(r.render(scene_of(in.body, poser.body(), garments, Vg, red), camera));
      label_frame(pictures.back(), result.frames[ks[i]]);
    }
    report_progress(progress, stage, static_cast<int>(ks.size()), static_cast<int>(ks.size()));
    return pictures;
  };
  if (pictures && num_frames > 0) {
    render::RenderOptions small = rop;
    // Portrait tiles: a standing figure fills them.
    small.width = std::max(16, rop.width / 4);
    small.height = std::max(16, rop.height / 2);
    const std::vector<int> ks = frames_for(c.output.strip_frames);
    render::TileOptions to;
    to.columns = static_cast<int>(ks.size());
    render::write_png(out_dir / "strip.png", render::tile_images(render_frames(ks, small, "strip"), to));
    add_image("strip.png", "frames " + std::to_string(ks.size()) + " evenly spaced over the motion");
  }
  // Violation pictures (violation_picture.h): square panels as tall as the
  // configured pictures; the frame is posed and verified again to paint it.
  render::RenderOptions vro = rop;
  vro.width = vro.height = std::min(rop.width, rop.height);
  std::optional<render::Renderer> violation_renderer;
  struct Posed {
    TriangleMesh body;
    std::vector<TriangleMesh> garments;
    std::vector<verify::FrameReport> reports;
  };
  auto posed_and_verified = [&](int source_frame) {
    Posed p{in.body, garments, {}};
    if (source_frame >= 0) {
      poser.pose(mo.full, source_frame);
      p.body.V = poser.body();
    }
    for (std::size_t g = 0; g < garments.size(); ++g) {
      if (source_frame >= 0) p.garments[g].V = poser.garment(g);
      p.reports.push_back(source_frame >= 0 ? verifiers[g]->verify(p.body.V, p.garments[g].V) : rest_reports[g]);
    }
    return p;
  };
  auto draw_violation = [&](const Posed& p, const Eigen::Vector3d& focus, double depth) {
    if (!violation_renderer) violation_renderer.emplace(vro);
    return violation_picture(*violation_renderer, p.body, p.garments, p.reports, focus, depth);
  };
  // Worst frames, each drawn at its deepest violation (inside vertices first,
  // then intersecting pairs, then touching or too-close vertices).
  json worst_json = json::array();
  for (std::size_t i = 0; pictures && i < worst.size(); ++i) {
    const int k = worst[i];
    const Posed p = posed_and_verified(mo.frames[k]);
    std::optional<Eigen::Vector3d> focus;
    double depth = 0;
    for (const verify::FrameReport& r : p.reports)
      for (const verify::InsideVertex& v : r.inside_vertices)
        if (!focus || v.depth > depth) focus = v.position, depth = v.depth;
    for (std::size_t g = 0; g < p.reports.size() && !focus; ++g) {
      const verify::FrameReport& r = p.reports[g];
      if (!r.pair_positions.empty()) focus = r.pair_positions.front();
      else if (!r.touching_vertices.empty()) focus = p.garments[g].V.row(r.touching_vertices.front()).transpose();
      else if (!r.too_close_vertices.empty()) focus = p.garments[g].V.row(r.too_close_vertices.front()).transpose();
    }
    TRYON_ASSERT(focus.has_value(), "a worst frame without a violation");
    const std::string file = "worst_" + std::to_string(i + 1) + ".png";
    render::write_png(out_dir / file, draw_violation(p, *focus, depth));
    add_image(file, "frame " + std::to_string(k) + " (source frame " + std::to_string(mo.frames[k]) +
                        "): the figure, and a close-up down a tunnel cut to its deepest violation");
    worst_json.push_back({{"frame", k}, {"source_frame", mo.frames[k]}, {"event", worst_event[i]}, {"image", file}});
    report["events"][worst_event[i]]["image"] = file;
  }
  report["worst_frames"] = worst_json;
  // Pictures of the violations the caller chose.
  if (options.violation_pictures) {
    for (const ViolationPictureRequest& q : options.violation_pictures()) {
      if (q.source_frame >= 0) {
        const auto at = std::find(mo.frames.begin(), mo.frames.end(), q.source_frame);
        if (at == mo.frames.end() || result.frames[at - mo.frames.begin()].garments.empty())
          throw InvalidInput("violation picture " + q.file + ": source frame " + std::to_string(q.source_frame) +
                             " was not verified");
      }
      render::write_png(out_dir / q.file, draw_violation(posed_and_verified(q.source_frame), q.focus, q.depth));
      result.written.push_back(q.file);
    }
  }
  timings["pictures_ms"] = ms_since(t);

  // Video.
  report["video"] = nullptr;
  if (c.output.video && num_frames > 1) {
    if (const auto ffmpeg = render::find_ffmpeg()) {
      t = Clock::now();
      const double fps = std::min(c.output.video_fps, static_cast<double>(mo.info["fps"]));
      const int count = std::max(2, static_cast<int>(std::lround(result.frames.back().time_s * fps)) + 1);
      render::RenderOptions vro = rop;
      // Three quarters of the picture size, even (yuv420p needs even sizes).
      vro.width = std::max(16, (rop.width * 3 / 4) / 2 * 2);
      vro.height = std::max(16, (rop.height * 3 / 4) / 2 * 2);
      // Hundreds of frames: one ray per pixel and a lighter occlusion estimate
      // (the stills keep the full quality).
      vro.supersampling = 1;
      vro.ao_samples = std::min(vro.ao_samples, 8);
      render::VideoOptions vopt;
      vopt.frames_per_second = fps;
      render::write_video(out_dir / "animation.mp4", render_frames(frames_for(count), vro, "video"), vopt);
      report["video"] = {{"file", "animation.mp4"}, {"frames", count}, {"fps", fps}};
      result.written.push_back("animation.mp4");
      timings["video_ms"] = ms_since(t);
    } else {
      report["video"] = {{"skipped", "ffmpeg is not installed (Debian package ffmpeg)"}};
    }
  }

  // glTF.
  report["glb"] = nullptr;
  if (c.output.glb && num_frames > 0) {
    t = Clock::now();
    report_progress(progress, "glb", 0, 0);
    const internal::GlbInputs gi{c, in.body, garments, in.garment_names, rig, mo, result.frames,
                                 in.avatar ? &*in.avatar : nullptr, in.avatar ? &in.body_skin : nullptr};
    report["glb"] = internal::write_glb(gi, poser, out_dir / "animation.glb");
    result.written.push_back("animation.glb");
    timings["glb_ms"] = ms_since(t);
  }

  // The 3D viewer's copy of the animation (viewer_track.h).
  report["viewer"] = nullptr;
  if (c.output.viewer && num_frames > 0) {
    t = Clock::now();
    report_progress(progress, "viewer", 0, 0);
    std::vector<internal::ViewerMesh> meshes = {{"body", "body", &in.body.F, in.body.num_vertices()}};
    for (std::size_t g = 0; g < garments.size(); ++g)
      meshes.push_back({in.garment_names[g], "garment", &garments[g].F, garments[g].num_vertices()});
    std::vector<internal::ViewerFrame> vframes;
    for (const FrameVerdict& fv : result.frames) {
      if (fv.garments.empty()) continue;
      internal::ViewerFrame vf{fv.frame, fv.time_s, frame_status_text(fv), {}, std::nullopt};
      double depth = -1;
      for (const GarmentFrameVerdict& gv : fv.garments) {
        vf.red_faces.push_back(gv.violating_faces);
        if (gv.violation_vertex >= 0 && gv.max_depth > depth) vf.violation = gv.violation_position, depth = gv.max_depth;
      }
      vframes.push_back(std::move(vf));
    }
    if (!vframes.empty()) {
      std::vector<int> event_frames;
      for (const internal::ViolationEvent& e : events) event_frames.push_back(e.worst_frame);
      const internal::ViewerTrack track = internal::build_viewer_track(
          meshes, vframes, event_frames,
          [&](int k, std::vector<const MatrixX3dR*>& P) {
            poser.pose(mo.full, mo.frames[k]);
            P[0] = &poser.body();
            for (std::size_t g = 0; g < garments.size(); ++g) P[g + 1] = &poser.garment(g);
          },
          c.output.viewer_max_bytes);
      report["viewer"] = track.meta;
      if (!track.bytes.empty()) {
        write_file_atomically(out_dir / "viewer.bin", track.bytes);
        result.written.push_back("viewer.bin");
      } else if (options.warn) {
        options.warn("no 3D viewer in report.html: " + track.meta.value("omitted", std::string()));
      }
    }
    timings["viewer_ms"] = ms_since(t);
  }

  report["images"] = images;
  timings["total_ms"] = ms_since(t_total);
  report["timings"] = timings;

  // The configuration used, the machine-readable report, then the page.
  result.written.insert(result.written.end(), {"config.json", "report.json", "timings.json", "report.html"});
  std::vector<std::string> outputs = result.written;
  std::sort(outputs.begin(), outputs.end());
  report["outputs"] = outputs;
  write_file_atomically(out_dir / "config.json", config_to_json(c).dump(2) + "\n");
  write_file_atomically(out_dir / "report.json", report.dump(2) + "\n");
  write_file_atomically(out_dir / "timings.json", timings.dump(2) + "\n");
  write_file_atomically(out_dir / "report.html", report::report_html(report, report::image_loader_from_folder(out_dir.string())));
  remove_stale_outputs(out_dir, earlier, result.written);
  return result;
}

PipelineConfig demo_config(const std::filesystem::path& bvh, bool quick) {
  PipelineConfig c;
  // A taller, broader body than the template, inside the feasible ranges.
  body::BodyParameters p = body::default_body_parameters();
  p.height = 1.82;
  p.shoulder_width = 0.40;
  p.chest_girth = 1.02;
  p.waist_girth = 0.88;
  p.hip_girth = 1.02;
  p.arm_length = 0.57;
  p.leg_length = 0.87;
  c.reshape = p;
  c.garments = {GarmentSource{}};  // the generated suit
  if (std::filesystem::exists(bvh)) c.motion.bvh = bvh.string();
  if (quick) {
    c.body.faces = 4000;
    c.garments[0].generate = "shirt";
    c.garments[0].faces = 2000;
    c.motion.fps = 10;
    c.motion.first_frame = 0;
    // 2 s of a 120 fps capture, or all of a shorter motion.
    c.motion.last_frame = c.motion.bvh.empty() ? -1 : std::min(240, motion::read_bvh(c.motion.bvh).num_frames - 1);
    c.motion.walk.duration_s = 2.0;
    c.motion.walk.fps = 10;
    c.output.width = 160;
    c.output.height = 120;
    c.output.strip_frames = 4;
    c.output.video = false;
    c.output.glb_max_frames = 20;
    c.output.worst_frames = 2;
  }
  return c;
}

}  // namespace tryon::pipeline
