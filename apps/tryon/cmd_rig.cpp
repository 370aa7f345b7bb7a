// tryon rig: skeleton (given or embedded) and bone-heat skin weights of a body,
// written to a rig folder. tryon pose: the body posed by a few joint rotations.
#include "cli_common.h"

#include "tryon/core/atomic_file.h"
#include "tryon/core/errors.h"
#include "tryon/core/timing.h"
#include "tryon/motion/rotation.h"
#include "tryon/motion/skeleton.h"
#include "tryon/rig/bone_heat.h"
#include "tryon/rig/embed_skeleton.h"
#include "tryon/rig/skin_weights_io.h"
#include "tryon/rig/skinning.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>

namespace tryon::app {

namespace {
namespace fs = std::filesystem;

struct RigCliOptions {
  std::string body, out, skeleton;
  MeshInputOptions input;
  rig::BoneHeatOptions heat;
  bool json = false;
};

// The skeleton of a body without --skeleton: embedded (docs/rig.md,
// "Embedding"); what the embedding fixed on the way (flipped faces, a
// reoriented body) is said on stderr.
motion::Skeleton embedded_skeleton(const TriangleMesh& body, const std::string& body_name) {
  const rig::EmbedResult e = rig::embed_skeleton(body);
  for (const std::string& m : e.messages) log_warning(body_name + ": " + m);
  return e.skeleton;
}

int run_rig(const RigCliOptions& o, const GlobalOptions& global) {
  PathChecks().input("BODY", o.body).input("--skeleton", o.skeleton).output_folder("-o", o.out).check();
  const auto t0 = Clock::now();
  log_info(global, "reading " + o.body);
  const TriangleMesh body = io::read_mesh(o.body, o.input.read_options());
  warn_if_implausible_body_height(body, o.body);
  const double read_ms = ms_since(t0);
  auto t1 = Clock::now();
  const motion::Skeleton skeleton =
      o.skeleton.empty() ? embedded_skeleton(body, o.body) : motion::read_skeleton(o.skeleton);
  const double skeleton_ms = ms_since(t1);
  log_info(global, "bone heat weights for " + std::to_string(body.num_vertices()) + " vertices");
  rig::BoneHeatReport report;
  const rig::SkinWeights weights = rig::bone_heat_weights(body, skeleton, o.heat, &report);
  for (const std::string& j : report.joints_outside) log_warning("joint " + j + " lies outside the body");
  if (report.is_inward)
    log_info(global, o.body + ": the faces point inward; bone heat does not depend on the orientation, weights "
                              "computed as is (`tryon info --repair` orients it outward)");
  if (!weights.fallback_vertices.empty())
    log_info(global, std::to_string(weights.fallback_vertices.size()) +
                         " vertices see no bone; their weights are diffused from their neighbours (rig.json lists them)");

  nlohmann::json summary = {
      {"format", "tryon-rig"},
      {"version", 1},
      {"body", o.body},
      {"body_vertices", body.num_vertices()},
      {"body_faces", body.num_faces()},
      {"skeleton", "skeleton.json"},
      {"skeleton_source", o.skeleton.empty() ? "embedded" : "file"},
      {"weights", "weights.bin"},
      {"max_influences", o.heat.max_influences},
      {"heat", o.heat.heat},
      {"min_weight", o.heat.min_weight},
      {"bones", report.num_bones},
      {"is_inward", report.is_inward},
      {"joints_outside", report.joints_outside},
      {"influences", weights.num_influences()},
      {"fallback_count", weights.fallback_vertices.size()},
      {"fallback_vertices", weights.fallback_vertices},
      {"diffused_count", report.num_invisible},
      {"nearest_bone_count", report.num_nearest_fallback},
      {"timings_ms",
       {{"read", read_ms},
        {"skeleton", skeleton_ms},
        {"weights",
         {{"checks", report.check.wall_ms},
          {"laplacian", report.laplacian.wall_ms},
          {"visibility", report.visibility.wall_ms},
          {"factor", report.factor.wall_ms},
          {"solve", report.solve.wall_ms},
          {"select", report.select.wall_ms},
          {"total", report.total.wall_ms}}},
        {"total", ms_since(t0)}}}};

  // Everything is computed before anything is written; each file is written
  // atomically, rig.json last (a folder with rig.json is complete).
  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (ec || !fs::is_directory(o.out)) throw IoError(o.out + ": cannot create the rig folder: " + ec.message());
  rig::save_skin_weights(fs::path(o.out) / "weights.bin", weights);
  motion::write_skeleton(fs::path(o.out) / "skeleton.json", skeleton);
  write_file_atomically(fs::path(o.out) / "rig.json", [&](std::ostream& s) { s << summary.dump(2) << "\n"; });
  if (o.json) {
    summary.erase("fallback_vertices");
    std::cout << summary.dump(2) << "\n";
  } else {
    std::cout << "rigged " << o.body << ": " << skeleton.num_joints() << " joints, " << body.num_vertices()
              << " vertices, " << weights.num_influences() << " influences (k " << o.heat.max_influences << "), "
              << weights.fallback_vertices.size() << " fallback vertices; weights " << report.total.wall_ms << " ms -> "
              << o.out << "\n";
  }
  return 0;
}

struct PoseCliOptions {
  std::string rig, body, out;
  std::vector<std::string> rotations;
  MeshInputOptions input;
  bool dqs = false;
};

// "l_elbow:0,0,90" -> (joint, Euler degrees about x, y, z).
std::pair<std::string, Eigen::Vector3d> parse_rotation(const std::string& text) {
  const auto colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0)
    throw InvalidInput("--rotate '" + text + "': expected JOINT:X,Y,Z (degrees), e.g. l_elbow:0,0,90");
  Eigen::Vector3d a;
  std::istringstream in(text.substr(colon + 1));
  char c1 = 0, c2 = 0;
  in >> a.x() >> c1 >> a.y() >> c2 >> a.z();
  if (!in || c1 != ',' || c2 != ',' || !(in >> std::ws).eof() || !a.allFinite())
    throw InvalidInput("--rotate '" + text + "': expected three comma-separated angles in degrees after the ':'");
  return {text.substr(0, colon), a};
}

int run_pose(const PoseCliOptions& o, const GlobalOptions& global) {
  const fs::path dir(o.rig);
  if (!fs::is_directory(dir)) throw InvalidInput(o.rig + ": not a rig folder (run tryon rig first)");
  PathChecks()
      .input("RIG skeleton", (dir / "skeleton.json").string())
      .input("RIG weights", (dir / "weights.bin").string())
      .input("BODY", o.body)
      .output("-o", o.out, mesh_output_extensions())
      .check();
  const motion::Skeleton skeleton = motion::read_skeleton(dir / "skeleton.json");
  const rig::SkinWeights weights = rig::load_skin_weights(dir / "weights.bin");
  if (weights.joint_names.size() != skeleton.joints.size())
    throw InvalidInput((dir / "weights.bin").string() + " has " + std::to_string(weights.joint_names.size()) +
                       " joints, " + (dir / "skeleton.json").string() + " " + std::to_string(skeleton.num_joints()));
  for (int j = 0; j < skeleton.num_joints(); ++j)
    if (weights.joint_names[j] != skeleton.joints[j].name)
      throw InvalidInput((dir / "weights.bin").string() + ": joint " + std::to_string(j) + " is '" +
                         weights.joint_names[j] + "', the skeleton's is '" + skeleton.joints[j].name + "'");
  const TriangleMesh body = io::read_mesh(o.body, o.input.read_options());
  rig::check_body_matches(weights, body, o.body);

  // Local rotations in the joint's bind frame (= the world axes): x first, then
  // y, then z, all about the fixed axes: q = Rz(c) Ry(b) Rx(a).
  std::vector<Eigen::Quaterniond> q(skeleton.num_joints(), Eigen::Quaterniond::Identity());
  std::vector<bool> seen(skeleton.num_joints(), false);
  for (const std::string& text : o.rotations) {
    const auto [name, a] = parse_rotation(text);
    const int j = skeleton.find(name);
    if (j < 0) throw InvalidInput("--rotate '" + text + "': no joint '" + name + "' in the skeleton");
    if (seen[j]) throw InvalidInput("--rotate: joint '" + name + "' given twice");
    seen[j] = true;
    q[j] = rig::local_rotation_degrees(a);
  }
  const auto T = rig::skinning_transforms_from_local(skeleton, q, skeleton.joints[0].position);
  TriangleMesh posed = body;
  posed.N.resize(0, 3);
  if (o.dqs) {
    rig::DualQuaternionSkinning(body.V, weights).apply(T, posed.V);
  } else {
    rig::LinearBlendSkinning(body.V, weights).apply(T, posed.V);
  }
  io::write_mesh(o.out, posed);
  log_info(global, std::string("posed ") + o.body + " (" + std::to_string(o.rotations.size()) + " rotation(s), " +
                       (o.dqs ? "dual quaternion" : "linear blend") + " skinning) -> " + o.out);
  return 0;
}

}  // namespace

Subcommand register_rig(CLI::App& app, const GlobalOptions& global) {
  auto o = std::make_shared<RigCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "rig", "Rig a closed body: the built-in skeleton (given, or embedded) and bone-heat skin weights, written to "
             "RIG_DIR/skeleton.json, weights.bin and rig.json");
  cmd->add_option("body", o->body, "Closed, outward-oriented body mesh in its bind pose (metres, y up, faces +z)")
      ->required();
  cmd->add_option("-o,--out", o->out, "Rig folder to write (created if missing)")->required();
  cmd->add_option("--skeleton", o->skeleton, "Use these joints (skeleton JSON, docs/motion.md) instead of embedding");
  cmd->add_option("--max-influences", o->heat.max_influences, "Joints per vertex, k (default 4)")
      ->check(number_in(1, 8));
  cmd->add_option("--heat", o->heat.heat, "Heat constant c of H = c / d^2 (default 1)")->check(number_above_at_most(0, 1e6));
  cmd->add_option("--min-weight", o->heat.min_weight, "Weights fade out at this level (subtracted before normalising, default 0.01)")
      ->check(number_in(0.0, 0.49));
  o->input.add_to(*cmd);
  cmd->add_flag("--json", o->json, "Print the summary (rig.json without the vertex list) as JSON");
  return {cmd, [o, &global]() { return run_rig(*o, global); }};
}

Subcommand register_pose(CLI::App& app, const GlobalOptions& global) {
  auto o = std::make_shared<PoseCliOptions>();
  CLI::App* cmd = app.add_subcommand("pose", "Pose a rigged body by joint rotations (a quick check of a rig)");
  cmd->add_option("rig", o->rig, "Rig folder from tryon rig")->required();
  cmd->add_option("body", o->body, "The body that was rigged (read with the same --group/--scale)")->required();
  cmd->add_option("--rotate", o->rotations,
                  "JOINT:X,Y,Z rotation in degrees about the joint's bind axes (= world x, y, z), applied x, then "
                  "y, then z; repeatable, e.g. --rotate l_elbow:0,0,90")
      ->allow_extra_args(false);
  cmd->add_flag("--dqs", o->dqs, "Dual quaternion skinning (default: linear blend skinning)");
  cmd->add_option("-o,--out", o->out, "Posed mesh to write")->required();
  o->input.add_to(*cmd);
  return {cmd, [o, &global]() { return run_pose(*o, global); }};
}

}  // namespace tryon::app
