#include "tryon/batch/rest_pose_job.h"

#include "job_pictures.h"
#include "tryon/pipeline/violation_picture.h"

#include "tryon/core/atomic_file.h"
#include "tryon/core/checksum.h"
#include "tryon/core/errors.h"
#include "tryon/core/timing.h"
#include "tryon/io/mesh_io.h"
#include "tryon/motion/bvh.h"
#include "tryon/verify/garment_scale.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <memory>
#include <optional>

namespace tryon::batch {

namespace {


TriangleMesh read_planned_mesh(const std::string& file, const std::string& sha256, double scale,
                               const std::vector<std::string>& groups) {
  planned_file_content(file, sha256);
  io::MeshReadOptions o;
  o.scale = scale;
  o.groups = groups;
  return io::read_mesh(file, o);
}

}  // namespace

void sort_violations(std::vector<Violation>& worst) {
  std::stable_sort(worst.begin(), worst.end(), [](const Violation& a, const Violation& b) {
    if (a.kind != b.kind) return a.kind == "inside_vertex";
    if (a.depth != b.depth) return a.depth > b.depth;
    if (a.frame != b.frame) return a.frame < b.frame;
    if (a.garment != b.garment) return a.garment < b.garment;
    return a.element < b.element;
  });
}

// The file's content, refused if it changed since the plan (the job id
// stands for that content).
std::string planned_file_content(const std::string& file, const std::string& sha256) {
  const std::string content = read_file_to_string(file);
  if (sha256_hex(content) != sha256)
    throw InvalidInput(file + ": changed since the plan (checksum differs); restore the planned content and run "
                              "`tryon batch run RUN_DIR --retry-failed`, or plan a new run folder for the new content");
  return content;
}

void add_frame_verdict(JobResult& res, int frame, const std::string& garment, const verify::FrameReport& r) {
  FrameVerdict v;
  v.frame = frame;
  v.garment = garment;
  v.status = r.status;
  v.reason = r.reason;
  v.intersecting_pairs = static_cast<int>(r.intersecting_pairs.size());
  v.inside_vertices = static_cast<int>(r.inside_vertices.size());
  v.too_close_vertices = static_cast<int>(r.too_close_vertices.size());
  for (const verify::InsideVertex& iv : r.inside_vertices) {
    v.max_depth = std::max(v.max_depth, iv.depth);
    res.worst.push_back({frame, garment, "inside_vertex", iv.vertex, -1, iv.position.x(), iv.position.y(),
                         iv.position.z(), iv.depth});
  }
  for (std::size_t k = 0; k < r.intersecting_pairs.size(); ++k)
    res.worst.push_back({frame, garment, "intersecting_pair", r.intersecting_pairs[k][0], r.intersecting_pairs[k][1],
                         r.pair_positions[k].x(), r.pair_positions[k].y(), r.pair_positions[k].z(), 0.0});
  // Keep the candidates bounded over long motions: the worst 10 survive.
  if (res.worst.size() > 200) {
    sort_violations(res.worst);
    res.worst.resize(10);
  }
  v.has_clearance = r.clearance.is_computed;
  if (v.has_clearance) {
    v.min_clearance = r.clearance.min;
    v.p01_clearance = r.clearance.p01;
    v.mean_clearance = r.clearance.mean;
  }
  res.verdicts.push_back(v);
}

void finish_job_result(JobResult& res) {
  sort_violations(res.worst);
  if (res.worst.size() > 10) res.worst.resize(10);
  double mean_sum = 0;
  int n = 0;
  for (const FrameVerdict& v : res.verdicts) {
    if (!v.has_clearance) continue;
    res.min_clearance = n == 0 ? v.min_clearance : std::min(res.min_clearance, v.min_clearance);
    res.p01_clearance = n == 0 ? v.p01_clearance : std::min(res.p01_clearance, v.p01_clearance);
    mean_sum += v.mean_clearance;
    ++n;
  }
  res.has_clearance = n > 0;
  if (n > 0) res.mean_clearance = mean_sum / n;
  res.status = status_of_verdicts_and_intervals(res);
}

verify::VerifyOptions verify_options_of(const JobSpec& spec) {
  verify::VerifyOptions o;
  const nlohmann::json p = nlohmann::json::parse(spec.pipeline_json);
  if (p.contains("verify")) {
    const nlohmann::json& v = p.at("verify");
    o.allow_contact = v.value("allow_contact", o.allow_contact);
    o.clearance_threshold = v.value("clearance_threshold", o.clearance_threshold);
    o.compute_clearance = v.value("compute_clearance", o.compute_clearance);
    o.check_body_self_intersections = v.value("check_body_self_intersections", o.check_body_self_intersections);
  }
  return o;
}

JobResult run_rest_pose_job(const JobSpec& spec, JobTimings& timings, const JobContext& context) {
  JobResult res;
  res.job_id = spec.id;
  res.executor = "rest-pose";
  const verify::VerifyOptions vo = verify_options_of(spec);
  const std::filesystem::path template_cache = context.template_cache();

  // Body.
  auto t0 = Clock::now();
  std::optional<body::Mannequin> mannequin;
  TriangleMesh body_mesh;
  if (spec.body.kind == BodySource::Kind::File) {
    body_mesh = read_planned_mesh(spec.body.file, spec.body.file_sha256, spec.body.scale, spec.body.groups);
  } else {
    if (spec.body.template_name != "mannequin")
      throw InvalidInput("body " + spec.body.id + ": unknown template \"" + spec.body.template_name + "\"");
    body::MannequinOptions mo;
    mo.target_faces = spec.body.faces;
    mo.seed = spec.body.seed;
    mo.template_cache = template_cache;
    mannequin = body::generate_mannequin(spec.body.parameters, mo);
    body_mesh = mannequin->mesh;
  }
  res.fit.emplace_back("body.vertices", body_mesh.num_vertices());
  res.fit.emplace_back("body.faces", body_mesh.num_faces());
  timings.add("body", ms_since(t0));

  // Garments.
  t0 = Clock::now();
  std::vector<TriangleMesh> garments;
  for (const GarmentItem& it : spec.garments.items) {
    if (it.kind == GarmentItem::Kind::File) {
      garments.push_back(read_planned_mesh(it.file, it.file_sha256, it.scale, it.groups));
    } else {
      if (!mannequin)
        throw InvalidInput("garment " + it.name + " is generated, which needs a generated body; body " + spec.body.id +
                           " is a file");
      body::GarmentOptions go;
      go.ease = it.ease;
      go.target_faces = it.faces;
      go.template_cache = template_cache;
      const body::Garment g = body::generate_garment(*mannequin, it.type, go);
      res.fit.emplace_back(it.name + ".min_ease", g.min_ease);
      res.fit.emplace_back(it.name + ".mean_ease", g.mean_ease);
      garments.push_back(g.mesh);
    }
    res.fit.emplace_back(it.name + ".vertices", garments.back().num_vertices());
    res.fit.emplace_back(it.name + ".faces", garments.back().num_faces());
    // In the body's units, on the body: a job of another unit fails, never clean.
    verify::check_garment_on_body(body_mesh.V, garments.back().V, "body " + spec.body.id, "garment " + it.name);
  }
  timings.add("garments", ms_since(t0));

  // Motion: read and range-checked; not applied (see the header).
  t0 = Clock::now();
  const std::string bvh_text = planned_file_content(spec.motion.file, spec.motion.file_sha256);
  const motion::BvhMotion bvh = motion::parse_bvh(bvh_text, spec.motion.file);
  res.motion_file_frames = bvh.num_frames;
  if (spec.motion.last >= bvh.num_frames || spec.motion.first < 0 || spec.motion.step < 1)
    throw InvalidInput(spec.motion.file + ": frame range [" + std::to_string(spec.motion.first) + ", " +
                       std::to_string(spec.motion.last) + "] step " + std::to_string(spec.motion.step) +
                       " does not fit its " + std::to_string(bvh.num_frames) + " frames");
  res.motion_frames = spec.motion.frames();
  timings.add("motion", ms_since(t0));

  // Rest pose verification, one verdict per garment.
  t0 = Clock::now();
  std::vector<verify::FrameReport> reports;
  for (std::size_t g = 0; g < garments.size(); ++g) {
    verify::SequenceVerifier verifier(body_mesh, garments[g], vo);
    reports.push_back(verifier.verify(body_mesh.V, garments[g].V));
    add_frame_verdict(res, -1, spec.garments.items[g].name, reports.back());
  }
  timings.add("verify", ms_since(t0));

  finish_job_result(res);
  if (wants_pictures(spec) && !res.worst.empty()) {
    t0 = Clock::now();
    const Violation& v = res.worst.front();
    render::RenderOptions ro;
    ro.width = ro.height = kWorstPicturePanel;
    const render::Renderer renderer(ro);
    attach_worst_picture(res, v,
                         pipeline::violation_picture(renderer, body_mesh, garments, reports,
                                                     Eigen::Vector3d(v.x, v.y, v.z), v.depth));
    timings.add("picture", ms_since(t0));
  }
  res.notes.push_back("rest pose only: the motion was read and its " + std::to_string(res.motion_frames.size()) +
                      " selected frames recorded, not applied (the animate pipeline replaces this executor)");
  return res;
}

}  // namespace tryon::batch
