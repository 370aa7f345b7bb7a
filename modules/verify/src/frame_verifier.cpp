#include "tryon/verify/frame_verifier.h"

#include "tryon/core/cgal_adapter.h"
#include "tryon/core/embree_scene.h"
#include "tryon/core/errors.h"
#include "tryon/core/geometry.h"
#include "tryon/core/timing.h"
#include "tryon/validate/intersections.h"
#include "tryon/validate/mesh_report.h"
#include "tryon/verify/garment_scale.h"
#include "tryon/verify/point_in_mesh.h"

#include "face_box_tree.h"

#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <optional>

namespace tryon::verify {

const char* to_string(FrameStatus s) {
  switch (s) {
    case FrameStatus::Clean: return "clean";
    case FrameStatus::Penetrating: return "penetrating";
    case FrameStatus::TooClose: return "too_close";
    case FrameStatus::Undecided: return "undecided";
  }
  return "?";
}

namespace {

// Connected components of the garment through its faces; unreferenced
// vertices are components of their own (they are points of G too).
std::vector<int> vertex_components(const TriangleMesh& mesh, int& count) {
  std::vector<int> parent(mesh.num_vertices());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 1; k < 3; ++k) {
      const int a = find(mesh.F(f, 0)), b = find(mesh.F(f, k));
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
  std::vector<int> component(mesh.num_vertices(), -1), id_of_root(mesh.num_vertices(), -1);
  count = 0;
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    const int r = find(v);
    if (id_of_root[r] < 0) id_of_root[r] = count++;
    component[v] = id_of_root[r];
  }
  return component;
}

bool all_finite(const MatrixX3dR& V) { return V.allFinite(); }

// Exact: the garment face lies on the closed outer side of the body face's
// plane and meets none of the body face's edges (see the header).
bool is_tolerated_contact(const TriangleMesh& garment, int g, const TriangleMesh& body, int b) {
  const cgal::Point b0 = cgal::point(body, body.F(b, 0)), b1 = cgal::point(body, body.F(b, 1)),
                    b2 = cgal::point(body, body.F(b, 2));
  if (CGAL::collinear(b0, b1, b2)) return false;
  cgal::Point gp[3];
  for (int k = 0; k < 3; ++k) {
    gp[k] = cgal::point(garment, garment.F(g, k));
    if (CGAL::orientation(b0, b1, b2, gp[k]) == CGAL::NEGATIVE) return false;
  }
  if (CGAL::collinear(gp[0], gp[1], gp[2])) return false;
  const cgal::Triangle tg(gp[0], gp[1], gp[2]);
  return !CGAL::do_intersect(tg, cgal::Segment(b0, b1)) && !CGAL::do_intersect(tg, cgal::Segment(b1, b2)) &&
         !CGAL::do_intersect(tg, cgal::Segment(b2, b0));
}

}  // namespace

struct SequenceVerifier::Impl {
  VerifyOptions options;
  TriangleMesh body, garment;
  validate::MeshReport body_topology;
  std::vector<int> component;
  int num_components = 0;
  std::vector<std::vector<int>> component_vertices;
  int frames_done = 0;
  // For each garment vertex, the body face nearest to it when distances were
  // last computed (-1 before): the start of its next search.
  std::vector<int> nearest_face;
  // The broad phase of the face pairs and of the rays: a box hierarchy per
  // mesh, built on the construction positions and refitted every frame
  // (face_box_tree.h), and the garment subtrees that are the parallel tasks.
  std::optional<internal::FaceBoxTree> body_tree, garment_tree;
  std::vector<int> garment_parts;
  // The body's distance queries, built on the first frame that needs
  // distances and refitted on later ones.
  std::unique_ptr<EmbreeScene> body_scene;

  struct FrameBoxes {
    std::vector<Box3, tbb::scalable_allocator<Box3>> body_face, garment_face;
    internal::FaceBoxTree::Boxes<Box3> body_node, garment_node;
  };
  FrameBoxes frame_boxes() const;
  std::vector<std::array<int, 2>> intersecting_face_pairs(const FrameBoxes& boxes) const;

  // The last call's positions and what they gave. A call on the same body
  // positions (the contact response verifies a frame after each of its
  // rounds) finds pairs and distances again only around the garment
  // vertices that moved: both depend on nothing else, so the answers are
  // those of a call from scratch.
  struct Last {
    bool has_pairs = false, has_distances = false;
    MatrixX3dR body_V, garment_V;
    FrameBoxes boxes;                        // at those positions
    std::vector<std::array<int, 2>> pairs;  // every pair sharing a point, tolerated contacts included
    std::vector<double> distances;           // per garment vertex, when has_distances
  } last;
  std::optional<std::vector<int>> garment_moved_since_last() const;
  std::vector<std::array<int, 2>> pairs_after_moving(const std::vector<int>& moved);
  std::vector<double> garment_to_body_distances();
  // The distances of `vertices` only, into d (sized to the garment).
  void garment_to_body_distances(const std::vector<int>& vertices, std::vector<double>& d);
  std::vector<PointClassification> classify_garment_vertices(const FrameBoxes& boxes,
                                                             const std::vector<char>& face_meets_body) const;
};

// Every face's box and the trees refitted to them, at the frame's positions.
SequenceVerifier::Impl::FrameBoxes SequenceVerifier::Impl::frame_boxes() const {
  FrameBoxes out;
  auto refit = [](const TriangleMesh& m, const internal::FaceBoxTree& tree, auto& face_box, auto& node_box) {
    face_box.resize(static_cast<std::size_t>(m.num_faces()));
    tbb::parallel_for(0, m.num_faces(), [&](int f) { face_box[f] = tryon::face_box(m, f); });
    node_box = tree.refit([&](int f) -> const Box3& { return face_box[f]; });
  };
  tbb::parallel_invoke([&] { refit(body, *body_tree, out.body_face, out.body_node); },
                       [&] { refit(garment, *garment_tree, out.garment_face, out.garment_node); });
  return out;
}

// Every (garment face, body face) pair sharing a point at the frame's
// positions, sorted: the pairs whose closed boxes overlap, found by the two
// refitted hierarchies, each decided by the exact test. The same list as
// validate::intersecting_face_pairs, which registers the body in a grid
// rebuilt for each call and queries it once per garment face.
std::vector<std::array<int, 2>> SequenceVerifier::Impl::intersecting_face_pairs(const FrameBoxes& boxes) const {
  std::vector<std::vector<std::array<int, 2>>> found(garment_parts.size());
  tbb::parallel_for(std::size_t{0}, garment_parts.size(), [&](std::size_t part) {
    internal::FaceBoxTree::for_each_near_pair(
        *garment_tree, boxes.garment_node, garment_parts[part], *body_tree, boxes.body_node, [&](int g, int b) {
          if (boxes_overlap(boxes.garment_face[g], boxes.body_face[b]) &&
              validate::do_faces_intersect(garment, g, body, b))
            found[part].push_back({g, b});
        });
  });
  std::vector<std::array<int, 2>> pairs;
  for (const auto& f : found) pairs.insert(pairs.end(), f.begin(), f.end());
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

// Distance from every garment vertex to the body (Embree point queries, the
// distance itself in double: approximate, for statistics and depths). The
// nearest face of the last frame starts each query (temporal coherence):
// its distance bounds the new one from above, so farther faces are culled
// at once; the answer is the nearest face whatever the start, ties broken by
// face index, so it equals an unbounded search's. (A search on the face
// pairs' own refitted tree, in doubles, found the same answers 8% slower
// than Embree's four-wide tree.)
std::vector<double> SequenceVerifier::Impl::garment_to_body_distances() {
  const int n = garment.num_vertices();
  std::vector<int> all(static_cast<std::size_t>(n));
  std::iota(all.begin(), all.end(), 0);
  std::vector<double> d(static_cast<std::size_t>(n));
  garment_to_body_distances(all, d);
  return d;
}

void SequenceVerifier::Impl::garment_to_body_distances(const std::vector<int>& vertices, std::vector<double>& d) {
  // Refitted only when the body moved (the contact response verifies one
  // frame several times).
  keep_scene_current(body_scene, body);
  const EmbreeScene& scene = *body_scene;
  const int n = garment.num_vertices();
  if (nearest_face.size() != static_cast<std::size_t>(n)) nearest_face.assign(n, -1);
  const double first_radius = 0.02 * bounding_box(body).diagonal().norm();
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, vertices.size(), 128), [&](const auto& range) {
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      const int v = vertices[i];
      const Eigen::Vector3d p = garment.V.row(v).transpose();
      ClosestSurfacePoint c;
      if (nearest_face[v] >= 0) {
        c = scene.closest_point_near(p, nearest_face[v]);
      } else {
        // A small first radius lets the tree cull early; most garment vertices
        // are within it, the rest search again without a bound.
        c = scene.closest_point(p, first_radius);
        if (!c.is_found) c = scene.closest_point(p);
      }
      d[v] = c.distance;
      nearest_face[v] = c.face;
    }
  });
}

// The garment vertices that moved since the last call, when it had the same
// body positions and found the pairs; nothing when everything is new, or
// when so much moved that starting afresh costs less.
std::optional<std::vector<int>> SequenceVerifier::Impl::garment_moved_since_last() const {
  if (!last.has_pairs || last.body_V.rows() != body.V.rows() || last.garment_V.rows() != garment.V.rows() ||
      last.body_V != body.V)
    return std::nullopt;
  std::vector<int> moved;
  for (int v = 0; v < garment.num_vertices(); ++v)
    if (garment.V.row(v) != last.garment_V.row(v)) moved.push_back(v);
  if (moved.size() > static_cast<std::size_t>(garment.num_vertices()) / 4) return std::nullopt;
  return moved;
}

// The last call's pairs, those of the faces around `moved` found again:
// each such face's new box against the body's tree, then the exact test.
// Updates last.boxes to the new garment positions.
std::vector<std::array<int, 2>> SequenceVerifier::Impl::pairs_after_moving(const std::vector<int>& moved) {
  std::vector<char> vertex_moved(static_cast<std::size_t>(garment.num_vertices()), 0), face_moved;
  for (int v : moved) vertex_moved[v] = 1;
  face_moved.assign(static_cast<std::size_t>(garment.num_faces()), 0);
  std::vector<int> faces;
  for (int f = 0; f < garment.num_faces(); ++f)
    if (vertex_moved[garment.F(f, 0)] || vertex_moved[garment.F(f, 1)] || vertex_moved[garment.F(f, 2)]) {
      face_moved[f] = 1;
      faces.push_back(f);
      last.boxes.garment_face[f] = face_box(garment, f);
    }
  last.boxes.garment_node = garment_tree->refit([&](int f) -> const Box3& { return last.boxes.garment_face[f]; });
  std::vector<std::vector<int>> hits(faces.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, faces.size(), 16), [&](const auto& range) {
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      const int g = faces[i];
      const Box3& box = last.boxes.garment_face[g];
      body_tree->for_each_face_that_may_meet(
          [&](const Box3& b) { return boxes_overlap(box, b); }, last.boxes.body_node,
          [&](int f) -> const Box3& { return last.boxes.body_face[f]; },
          [&](int b) {
            if (validate::do_faces_intersect(garment, g, body, b)) hits[i].push_back(b);
          });
    }
  });
  std::vector<std::array<int, 2>> pairs;
  for (const auto& pr : last.pairs)
    if (!face_moved[pr[0]]) pairs.push_back(pr);
  for (std::size_t i = 0; i < faces.size(); ++i)
    for (int b : hits[i]) pairs.push_back({faces[i], b});
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

// Every garment vertex classified exactly against the body, with one exact
// test per class of vertices joined by edges of faces that share no point
// with the body (`face_meets_body`, from the complete exact pair list). Such
// an edge lies in a face that never meets the body's surface, so its two
// ends have the same winding number; the classes are the pieces the
// crossings cut the garment into, and a vertex on the surface is a class of
// its own (every face around it meets the body). A representative whose
// every ray is degenerate hands over to the next vertex of its class.
std::vector<PointClassification> SequenceVerifier::Impl::classify_garment_vertices(
    const FrameBoxes& boxes, const std::vector<char>& face_meets_body) const {
  const int n = garment.num_vertices();
  std::vector<int> parent(static_cast<std::size_t>(n));
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (int f = 0; f < garment.num_faces(); ++f)
    if (!face_meets_body[f])
      for (int k = 1; k < 3; ++k) {
        const int a = find(garment.F(f, 0)), b = find(garment.F(f, k));
        if (a != b) parent[std::max(a, b)] = std::min(a, b);
      }
  // Each class's members, by increasing index (the root is the smallest).
  std::vector<std::vector<int>> members(static_cast<std::size_t>(n));
  std::vector<int> roots;
  for (int v = 0; v < n; ++v) {
    const int r = find(v);
    if (r == v) roots.push_back(v);
    members[r].push_back(v);
  }
  // The faces along each ray from the body's tree, refitted for this frame.
  const SegmentFaces along_ray = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                     const std::function<void(int)>& visit) {
    body_tree->for_each_face_that_may_meet([&](const Box3& box) { return internal::segment_may_meet_box(a, b, box); },
                                           boxes.body_node,
                                           [&](int f) -> const Box3& { return boxes.body_face[f]; }, visit);
  };
  std::vector<PointClassification> result(static_cast<std::size_t>(n));
  const Eigen::AlignedBox3d body_box = bounding_box(body);  // once, not once per ray (13,380 vertices)
  tbb::parallel_for(std::size_t{0}, roots.size(), [&](std::size_t i) {
    const std::vector<int>& m = members[roots[i]];
    PointClassification c;
    for (int v : m) {
      c = classify_point(body, body_box, garment.V.row(v).transpose(), along_ray);
      if (c.side != PointSide::Undecided) break;
    }
    for (int v : m) result[v] = c;
  });
  return result;
}

SequenceVerifier::SequenceVerifier(const TriangleMesh& body, const TriangleMesh& garment, const VerifyOptions& options)
    : impl_(std::make_unique<Impl>()) {
  check_mesh(body, "body");
  check_mesh(garment, "garment");
  if (!(options.clearance_threshold >= 0) || !std::isfinite(options.clearance_threshold))
    throw InvalidInput("clearance threshold must be finite and >= 0");
  impl_->options = options;
  impl_->body.F = body.F;
  impl_->garment.F = garment.F;
  impl_->body.V = body.V;
  impl_->garment.V = garment.V;
  validate::MeshAnalysisOptions topology_only;
  topology_only.check_self_intersections = false;
  impl_->body_topology = validate::analyse_mesh(body, topology_only);
  impl_->component = vertex_components(garment, impl_->num_components);
  impl_->body_tree.emplace(body.V, body.F);
  impl_->garment_tree.emplace(garment.V, garment.F);
  impl_->garment_parts = impl_->garment_tree->subtrees(256);
  impl_->component_vertices.resize(impl_->num_components);
  for (int v = 0; v < garment.num_vertices(); ++v) impl_->component_vertices[impl_->component[v]].push_back(v);
}

SequenceVerifier::~SequenceVerifier() = default;

const std::vector<int>& SequenceVerifier::garment_component_of_vertex() const { return impl_->component; }

FrameReport SequenceVerifier::verify(const MatrixX3dR& V_body, const MatrixX3dR& V_garment) {
  const auto t_start = Clock::now();
  Impl& s = *impl_;
  const VerifyOptions& o = s.options;
  FrameReport r;
  r.garment_components = s.num_components;
  const validate::MeshReport& topo = s.body_topology;
  r.body_closed = topo.is_closed();
  r.body_manifold = topo.is_manifold();
  r.body_oriented = topo.is_oriented();
  auto undecided = [&](const std::string& why) {
    r.status = FrameStatus::Undecided;
    r.reason = why;
    r.timings.total_ms = ms_since(t_start);
    return r;
  };
  if (V_body.rows() != s.body.num_vertices())
    return undecided("body has " + std::to_string(V_body.rows()) + " vertices, expected " +
                     std::to_string(s.body.num_vertices()) + " (as in the first frame)");
  if (V_garment.rows() != s.garment.num_vertices())
    return undecided("garment has " + std::to_string(V_garment.rows()) + " vertices, expected " +
                     std::to_string(s.garment.num_vertices()) + " (as in the first frame)");
  if (s.body.num_faces() == 0 || s.garment.num_vertices() == 0) return undecided("empty mesh");
  if (!all_finite(V_body)) return undecided("body has non-finite coordinates");
  if (!all_finite(V_garment)) return undecided("garment has non-finite coordinates");
  // A garment in other units than the body lies outside it, "clean": never.
  if (o.require_same_units)
    if (const auto problem = garment_scale_problem(V_body, V_garment)) return undecided("units? " + *problem);
  s.body.V = V_body;
  s.garment.V = V_garment;

  // 1. Body validity. Topology is the construction's; orientation sign and
  // self-intersections depend on the frame's positions.
  const auto t_body = Clock::now();
  if (!r.body_closed)
    return undecided("body is not closed (" + std::to_string(topo.boundary_loops.size()) + " boundary loops" +
                     (topo.non_manifold_edges.empty() ? "" : ", non-manifold edges") + ")");
  if (!r.body_manifold) return undecided("body is not 2-manifold");
  if (!r.body_oriented) return undecided("body faces are not consistently oriented");
  // The sign on coordinates rescaled to unit size: a valid body of any scale
  // is outward (core/geometry.h).
  r.body_outward = unit_scaled_signed_volume(s.body.V, s.body.F) > 0;
  if (!r.body_outward) return undecided("body faces point inward (negative volume): orient it outward first");
  if (o.check_body_self_intersections && (s.frames_done == 0 || o.body_self_intersections_every_frame)) {
    r.body_self_intersections_checked = true;
    r.body_self_intersecting_pairs = static_cast<int>(validate::self_intersecting_face_pairs(s.body).size());
    if (r.body_self_intersecting_pairs > 0)
      r.inside_rule = "winding number (nonzero rule); the body self-intersects, so ray parity would differ";
  }
  ++s.frames_done;
  r.timings.body_check_ms = ms_since(t_body);

  // 2. Every garment-body face pair that shares a point (exact).
  const auto t_pairs = Clock::now();
  // After the same body and a few garment vertices moved, only the pairs
  // around them are found again (Impl::Last).
  const std::optional<std::vector<int>> moved = s.garment_moved_since_last();
  std::vector<std::array<int, 2>> pairs;
  if (moved) {
    pairs = s.pairs_after_moving(*moved);
  } else {
    s.last.boxes = s.frame_boxes();
    pairs = s.intersecting_face_pairs(s.last.boxes);
  }
  const bool had_distances = s.last.has_distances;  // for the positions before
  s.last.has_pairs = true;
  s.last.has_distances = false;
  s.last.body_V = s.body.V;
  s.last.garment_V = s.garment.V;
  s.last.pairs = pairs;
  const Impl::FrameBoxes& boxes = s.last.boxes;
  // Every garment face sharing a point with the body, tolerated or not.
  std::vector<char> face_meets_body(static_cast<std::size_t>(s.garment.num_faces()), 0);
  for (const auto& pr : pairs) face_meets_body[pr[0]] = 1;
  if (o.allow_contact) {
    std::vector<char> tolerated(pairs.size(), 0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, pairs.size(), 64), [&](const auto& range) {
      for (std::size_t i = range.begin(); i != range.end(); ++i)
        tolerated[i] = is_tolerated_contact(s.garment, pairs[i][0], s.body, pairs[i][1]) ? 1 : 0;
    });
    std::vector<std::array<int, 2>> kept;
    for (std::size_t i = 0; i < pairs.size(); ++i)
      if (tolerated[i]) ++r.tolerated_contacts;
      else kept.push_back(pairs[i]);
    pairs = std::move(kept);
  }
  r.intersecting_pairs = std::move(pairs);
  for (const auto& pr : r.intersecting_pairs) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) c += V_garment.row(s.garment.F(pr[0], k)).transpose();
    r.pair_positions.push_back(c / 3.0);
  }
  r.timings.pairs_ms = ms_since(t_pairs);

  // 3. Inside vertices: one exact test per component suffices when no face
  // crosses; otherwise every vertex is classified for the full list (one
  // exact test per piece the crossings cut the garment into).
  const auto t_inside = Clock::now();
  bool classify_all = !r.intersecting_pairs.empty();
  for (int c = 0; c < s.num_components && !classify_all; ++c) {
    bool proven_outside = false;
    for (int v : s.component_vertices[c]) {
      const PointClassification pc = classify_point_brute_force(s.body, V_garment.row(v).transpose());
      if (pc.side == PointSide::Outside) {
        proven_outside = true;
        break;
      }
      if (pc.side == PointSide::Inside || (pc.side == PointSide::OnBoundary && !o.allow_contact)) {
        classify_all = true;  // inside, or touching (a violation): list everything
        break;
      }
      // On the boundary with contact allowed, or undecided: try the next vertex.
    }
    if (!proven_outside && !classify_all)
      return undecided("garment component " + std::to_string(c) + ": no vertex could be proven outside the body");
  }
  if (classify_all) {
    r.all_vertices_classified = true;
    const int n = s.garment.num_vertices();
    const std::vector<PointClassification> result = s.classify_garment_vertices(boxes, face_meets_body);
    for (int v = 0; v < n; ++v) {
      if (result[v].side == PointSide::Undecided)
        return undecided("garment vertex " + std::to_string(v) + ": every ray direction was degenerate");
      if (result[v].side == PointSide::Inside)
        r.inside_vertices.push_back({v, V_garment.row(v).transpose(), 0.0, result[v].winding_number});
      if (result[v].side == PointSide::OnBoundary) r.touching_vertices.push_back(v);
    }
  }
  r.timings.inside_ms = ms_since(t_inside);

  // 4. Distances: clearance statistics, penetration depths, threshold.
  const auto t_clear = Clock::now();
  const bool need_distances = o.compute_clearance || o.clearance_threshold > 0 || !r.inside_vertices.empty();
  if (need_distances) {
    const int n = s.garment.num_vertices();
    std::vector<double> d;
    if (moved && had_distances) {
      d = std::move(s.last.distances);
      s.garment_to_body_distances(*moved, d);
    } else {
      d = s.garment_to_body_distances();
    }
    s.last.distances = d;
    s.last.has_distances = true;
    for (InsideVertex& iv : r.inside_vertices) iv.depth = d[iv.vertex];
    if (o.compute_clearance || o.clearance_threshold > 0) {
      // Clearance is measured over the vertices not inside (an inside vertex's
      // distance is its depth, reported with it).
      std::vector<char> inside(n, 0);
      for (const InsideVertex& iv : r.inside_vertices) inside[iv.vertex] = 1;
      std::vector<double> outside;
      outside.reserve(n);
      ClearanceStats& c = r.clearance;
      c.is_computed = true;
      c.min = std::numeric_limits<double>::infinity();
      double sum = 0;
      for (int v = 0; v < n; ++v) {
        if (inside[v]) continue;
        outside.push_back(d[v]);
        sum += d[v];
        if (d[v] < c.min) {
          c.min = d[v];
          c.argmin_vertex = v;
        }
        if (o.clearance_threshold > 0 && d[v] < o.clearance_threshold) r.too_close_vertices.push_back(v);
      }
      if (!outside.empty()) {
        c.mean = sum / static_cast<double>(outside.size());
        const std::size_t k = static_cast<std::size_t>(std::floor(0.01 * static_cast<double>(outside.size() - 1)));
        std::nth_element(outside.begin(), outside.begin() + static_cast<std::ptrdiff_t>(k), outside.end());
        c.p01 = outside[k];
      } else {
        c.min = 0;
      }
      if (o.per_vertex_distances) c.per_vertex = std::move(d);
    }
  }
  r.timings.clearance_ms = ms_since(t_clear);

  if (!r.intersecting_pairs.empty() || !r.inside_vertices.empty() ||
      (!o.allow_contact && !r.touching_vertices.empty()))
    r.status = FrameStatus::Penetrating;
  else if (!r.too_close_vertices.empty())
    r.status = FrameStatus::TooClose;
  else
    r.status = FrameStatus::Clean;
  r.timings.total_ms = ms_since(t_start);
  return r;
}

long long violation_count(const FrameReport& r) {
  if (r.status == FrameStatus::Undecided) return std::numeric_limits<long long>::max() / 4;
  return static_cast<long long>(r.intersecting_pairs.size() + r.inside_vertices.size() + r.touching_vertices.size() +
                                r.too_close_vertices.size());
}

std::vector<int> violation_vertices(const FrameReport& r, const MatrixX3iR& garment_F) {
  std::vector<int> v(r.touching_vertices.begin(), r.touching_vertices.end());
  v.insert(v.end(), r.too_close_vertices.begin(), r.too_close_vertices.end());
  for (const InsideVertex& iv : r.inside_vertices) v.push_back(iv.vertex);
  for (const auto& pr : r.intersecting_pairs)
    for (int k = 0; k < 3; ++k) v.push_back(garment_F(pr[0], k));
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  return v;
}

FrameReport verify_frame(const TriangleMesh& body, const TriangleMesh& garment, const VerifyOptions& options) {
  SequenceVerifier verifier(body, garment, options);
  return verifier.verify(body.V, garment.V);
}

}  // namespace tryon::verify
