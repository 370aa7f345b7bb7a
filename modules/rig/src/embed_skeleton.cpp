#include "tryon/rig/embed_skeleton.h"

#include "body_frame.h"
#include "discrete_embedding.h"
#include "distance_field.h"
#include "medial_graph.h"
#include "refine_embedding.h"

#include "tryon/core/errors.h"
#include "tryon/validate/mesh_report.h"

#include <chrono>
#include <cmath>
#include <sstream>

namespace tryon::rig {

using Eigen::Vector3d;

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string fmt(double v, int digits = 3) {
  std::ostringstream s;
  s.precision(digits);
  s << v;
  return s.str();
}

// The input checks of the issue: one closed, 2-manifold, consistently
// oriented component. Returns its report (signed volume, orientation).
validate::ComponentReport check_body_topology(const TriangleMesh& body) {
  validate::MeshAnalysisOptions ao;
  ao.check_self_intersections = false;
  const validate::MeshReport r = validate::analyse_mesh(body, ao);
  const std::string repair = "; run `tryon info --repair` (or select the body's group with --group)";
  std::vector<std::string> problems;
  if (r.components.size() != 1) {
    std::string s = std::to_string(r.components.size()) + " connected components (sizes in faces:";
    for (std::size_t c = 0; c < r.components.size() && c < 5; ++c) s += " " + std::to_string(r.components[c].num_faces);
    if (r.components.size() > 5) s += " ...";
    problems.push_back(s + ")");
  }
  if (!r.boundary_loops.empty()) {
    int edges = 0;
    for (const auto& loop : r.boundary_loops) edges += static_cast<int>(loop.size());
    problems.push_back(std::to_string(r.boundary_loops.size()) + " boundary loops (" + std::to_string(edges) +
                       " boundary edges, the first loop through vertex " + std::to_string(r.boundary_loops[0][0]) +
                       "): the surface is not closed");
  }
  if (!r.non_manifold_edges.empty())
    problems.push_back(std::to_string(r.non_manifold_edges.size()) + " non-manifold edges (the first between vertices " +
                       std::to_string(r.non_manifold_edges[0][0]) + " and " +
                       std::to_string(r.non_manifold_edges[0][1]) + ")");
  if (!r.non_manifold_vertices.empty())
    problems.push_back(std::to_string(r.non_manifold_vertices.size()) + " non-manifold vertices (the first is vertex " +
                       std::to_string(r.non_manifold_vertices[0]) + ")");
  if (!r.inconsistent_edges.empty())
    problems.push_back(std::to_string(r.inconsistent_edges.size()) +
                       " edges whose two faces disagree in orientation (the first between vertices " +
                       std::to_string(r.inconsistent_edges[0][0]) + " and " +
                       std::to_string(r.inconsistent_edges[0][1]) + ")");
  if (!problems.empty()) {
    std::string msg = "skeleton embedding needs one closed 2-manifold surface, but the body has ";
    for (std::size_t i = 0; i < problems.size(); ++i) msg += (i ? "; " : "") + problems[i];
    throw TopologyError(msg + repair);
  }
  return r.components[0];
}

// The checks that catch a wrong skeleton (section "Result checks" of docs/rig.md).
void check_result(const motion::Skeleton& s, const internal::DistanceField& field, double height) {
  auto P = [&](const char* name) { return s.joints[s.find(name)].position; };
  auto fail = [](const std::string& what) {
    throw SolverError("skeleton embedding failed its checks: " + what +
                      "; the body may not be a human in a T- or A-pose (docs/rig.md)");
  };
  for (const auto& [l, r] : s.symmetric_pairs)
    if (!(s.joints[l].position.x() > s.joints[r].position.x()))
      fail(s.joints[l].name + " is not on the body's left (+x) of " + s.joints[r].name +
           (s.joints[l].role == motion::JointRole::Knee || s.joints[l].role == motion::JointRole::Ankle
                ? " (legs crossed)"
                : ""));
  for (const auto& j : s.joints) {
    const double d = field.exact(j.position);
    if (d < -0.005 * height) fail(j.name + " lies outside the body (" + fmt(-d * 100) + " cm)");
  }
  if (!(P("head").y() > P("neck").y() && P("neck").y() > P("spine_3").y() && P("spine_1").y() > P("pelvis").y()))
    fail("the spine does not rise from the pelvis to the head");
  for (const char* side : {"l_", "r_"}) {
    const std::string p = side;
    if (!(P((p + "hip").c_str()).y() > P((p + "knee").c_str()).y() &&
          P((p + "knee").c_str()).y() > P((p + "ankle").c_str()).y()))
      fail(p + "hip, knee and ankle are not in order from top to bottom");
    const double sgn = p == "l_" ? 1.0 : -1.0;
    const double xs = sgn * P((p + "shoulder").c_str()).x(), xe = sgn * P((p + "elbow").c_str()).x(),
                 xw = sgn * P((p + "wrist").c_str()).x();
    if (!(xe > xs && xw > xe)) fail(p + "shoulder, elbow and wrist do not go outward in order");
    if (!(P((p + "toe").c_str()).z() > P((p + "ankle").c_str()).z()))
      fail(p + "toe is not in front of the ankle (the body may face backwards)");
  }
}

}  // namespace

void check_body_size_in_metres(const TriangleMesh& body, const std::string& name, const EmbedOptions& options) {
  if (body.num_vertices() == 0) return;
  const Eigen::Vector3d sides = bounding_box(body).sizes();
  // No person is thicker than max_height in every direction, or longer than
  // twice it in any (a T-pose's arm span is about the height).
  if (sides.maxCoeff() >= options.min_height && sides.minCoeff() <= options.max_height &&
      sides.maxCoeff() <= 2 * options.max_height)
    return;
  throw InvalidInput(name + ": the body's bounding box is " + fmt(sides.x(), 4) + " x " + fmt(sides.y(), 4) + " x " +
                     fmt(sides.z(), 4) + " units: not a person in metres (height " + fmt(options.min_height) + " to " +
                     fmt(options.max_height) +
                     " m); lengths here are metres (clearance, ease, binding reach). Read a file in millimetres with "
                     "--scale 0.001, centimetres --scale 0.01, decimetres --scale 0.1 (MakeHuman's base.obj)");
}

EmbedResult embed_skeleton(const TriangleMesh& input, const EmbedOptions& options) {
  const auto t_start = Clock::now();
  check_mesh(input, "body");
  if (input.is_empty()) throw InvalidInput("skeleton embedding: the body has no faces");
  if (!(options.min_cell_fraction > 0 && options.min_cell_fraction < 0.1))
    throw InvalidInput("skeleton embedding: min_cell_fraction must be in (0, 0.1)");
  if (!(options.coarse_cell_fraction >= options.min_cell_fraction && options.coarse_cell_fraction < 0.5))
    throw InvalidInput("skeleton embedding: coarse_cell_fraction must be in [min_cell_fraction, 0.5)");
  if (!(options.medial_cell_ratio > 0)) throw InvalidInput("skeleton embedding: medial_cell_ratio must be > 0");
  if (!(options.min_sphere_fraction > 0 && options.min_sphere_fraction < 0.1))
    throw InvalidInput("skeleton embedding: min_sphere_fraction must be in (0, 0.1)");
  EmbedResult result;
  auto t = Clock::now();
  auto stage = [&](const char* name) {
    result.timings.push_back({name, seconds_since(t)});
    t = Clock::now();
  };

  // 1. Input checks; faces pointing inward are flipped.
  const validate::ComponentReport component = check_body_topology(input);
  const double volume = component.signed_volume;
  TriangleMesh body;
  body.V = input.V;
  body.F = input.F;
  if (!component.is_outward) {  // closed and oriented: inward (the sign at any scale)
    body.F.col(1).swap(body.F.col(2));
    result.are_faces_flipped = true;
    result.messages.push_back("the faces pointed inward (signed volume " + fmt(volume) +
                              "); flipped them for the embedding");
  }
  stage("checks");

  // 2. Frame: up axis and facing from the shape; rotate into the project frame.
  const internal::BodyFrame frame = internal::detect_body_frame(body);
  result.rotation = frame.rotation;
  result.is_reoriented = !frame.rotation.isIdentity(0);
  if (result.is_reoriented) {
    if (!options.is_reorienting)
      throw InvalidInput("skeleton embedding: the body is not y-up facing +z (" + frame.description +
                         "); rotate it, or let the embedding do it (is_reorienting)");
    result.messages.push_back("the body is " + frame.description +
                              "; rotated it into y-up facing +z for the embedding (joints are in the input's frame)");
  }
  body.V = body.V * frame.rotation.transpose();
  const Eigen::AlignedBox3d box = bounding_box(body);
  const double height = box.sizes().y();
  result.height = height;
  if (!(height >= options.min_height && height <= options.max_height))
    throw InvalidInput("skeleton embedding: the body is " + fmt(height, 4) +
                       " units tall along its up axis; expected metres in [" + fmt(options.min_height) + ", " +
                       fmt(options.max_height) +
                       "]. Read a file in millimetres with --scale 0.001, centimetres --scale 0.01, decimetres --scale 0.1");
  stage("frame");

  // 3. Signed distance field (octree).
  internal::DistanceFieldOptions fo;
  fo.min_cell = options.min_cell_fraction * height;
  fo.coarse_cell = options.coarse_cell_fraction * height;
  fo.medial_cell_ratio = options.medial_cell_ratio;
  fo.min_thickness = options.min_sphere_fraction * height;
  const internal::DistanceField field(body, fo);
  result.num_octree_cells = field.num_cells();
  result.num_distance_samples = static_cast<int>(field.samples().size());
  stage("distance field");

  // 4. Medial spheres and their graph.
  const internal::MedialGraph graph = internal::medial_graph(field, options.min_sphere_fraction * height);
  result.num_medial_points = graph.num_medial_points;
  result.num_spheres = graph.num_nodes();
  result.num_graph_edges = graph.num_edges;
  if (graph.num_nodes() < 17)
    throw SolverError("skeleton embedding: the medial graph has only " + std::to_string(graph.num_nodes()) +
                      " spheres; the body is too thin or too small for the skeleton");
  stage("medial graph");

  // 5. Discrete embedding.
  const double mid_x = frame.mid_plane_x;
  const internal::DiscreteEmbedding discrete = internal::discrete_embedding(graph, height, box.min().y(), mid_x);
  result.penalty = discrete.penalty;
  stage("discrete embedding");

  // 6. Refinement into the full skeleton.
  motion::Skeleton skeleton = internal::refine_embedding(body, field, graph, discrete, height, box.min().y());
  stage("refinement");
  if (options.is_checking_result) check_result(skeleton, field, height);
  for (auto& j : skeleton.joints) {
    j.position = frame.rotation.transpose() * j.position;
    if (j.end) j.end = Vector3d(frame.rotation.transpose() * *j.end);
  }
  skeleton.name = "embedded";
  skeleton.has_positions = true;
  result.skeleton = std::move(skeleton);
  stage("checks of the result");
  result.timings.push_back({"total", seconds_since(t_start)});
  return result;
}

}  // namespace tryon::rig
