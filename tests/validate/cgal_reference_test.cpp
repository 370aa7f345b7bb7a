// The exact narrow phase checked against CGAL's own functions (issue 26), on
// meshes made to hit the predicates' hard cases: faces that only touch,
// coplanar overlaps, vertices on other faces, folds.
//   - within one mesh: validate::self_intersecting_face_pairs against
//     CGAL::Polygon_mesh_processing::self_intersections;
//   - between two meshes: validate::intersecting_face_pairs and the frame
//     verifier's pairs against CGAL::box_intersection_d with
//     CGAL::do_intersect(Triangle_3, Triangle_3), and the verdict "they
//     meet" against CGAL::Polygon_mesh_processing::do_intersect.
#include "tryon/core/cgal_adapter.h"
#include "tryon/core/mesh.h"
#include "tryon/validate/intersections.h"
#include "tryon/verify/frame_verifier.h"

#include <CGAL/Polygon_mesh_processing/intersection.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/box_intersection_d.h>

#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <random>
#include <vector>

using namespace tryon;
namespace PMP = CGAL::Polygon_mesh_processing;

namespace {

using Pairs = std::vector<std::array<int, 2>>;

Pairs cgal_self_intersections(const TriangleMesh& mesh) {
  const cgal::SurfaceMesh sm = cgal::to_surface_mesh(mesh);
  std::vector<std::pair<cgal::SurfaceMesh::Face_index, cgal::SurfaceMesh::Face_index>> found;
  PMP::self_intersections(sm, std::back_inserter(found));
  Pairs pairs;
  for (const auto& [f, g] : found) {
    const int a = static_cast<int>(f), b = static_cast<int>(g);
    pairs.push_back({std::min(a, b), std::max(a, b)});
  }
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

// Every (face of A, face of B) that share a point, by CGAL's box
// intersection and its exact triangle test.
Pairs cgal_intersecting_pairs(const TriangleMesh& A, const TriangleMesh& B) {
  using Box = CGAL::Box_intersection_d::Box_with_handle_d<double, 3, int, CGAL::Box_intersection_d::ID_EXPLICIT>;
  auto boxes = [](const TriangleMesh& m) {
    std::vector<Box> out;
    for (int f = 0; f < m.num_faces(); ++f) out.emplace_back(cgal::triangle(m, f).bbox(), f);
    return out;
  };
  std::vector<Box> a = boxes(A), b = boxes(B);
  Pairs pairs;
  CGAL::box_intersection_d(a.begin(), a.end(), b.begin(), b.end(), [&](const Box& x, const Box& y) {
    if (CGAL::do_intersect(cgal::triangle(A, x.handle()), cgal::triangle(B, y.handle())))
      pairs.push_back({x.handle(), y.handle()});
  });
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

// Vertices snapped to a grid of step h: many exactly coplanar faces and
// vertices exactly on other faces once two such meshes meet.
TriangleMesh snapped(TriangleMesh m, double h) {
  for (Eigen::Index v = 0; v < m.V.rows(); ++v)
    for (int k = 0; k < 3; ++k) m.V(v, k) = std::round(m.V(v, k) / h) * h;
  return m;
}

int degenerate_face_count(const TriangleMesh& m) {
  int n = 0;
  for (int f = 0; f < m.num_faces(); ++f) n += validate::is_degenerate_face(m, f) ? 1 : 0;
  return n;
}

// An axis-aligned box, 12 outward triangles.
TriangleMesh box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  TriangleMesh m;
  m.V.resize(8, 3);
  for (int i = 0; i < 8; ++i) m.V.row(i) << (i & 1 ? hi : lo).x(), (i & 2 ? hi : lo).y(), (i & 4 ? hi : lo).z();
  m.F.resize(12, 3);
  m.F << 0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4, 2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5;
  return m;
}

// Two meshes as one (two components), the second's vertices after the first's.
TriangleMesh joined(const TriangleMesh& a, const TriangleMesh& b) {
  TriangleMesh m;
  m.V.resize(a.V.rows() + b.V.rows(), 3);
  m.V << a.V, b.V;
  m.F.resize(a.F.rows() + b.F.rows(), 3);
  m.F << a.F, (b.F.array() + static_cast<int>(a.V.rows())).matrix();
  return m;
}

// A closed sphere dented so far that the dent passes through the far side:
// a folded, self-intersecting surface that is still a valid polygon mesh.
TriangleMesh dented_sphere(double depth) {
  TriangleMesh m = make_icosphere(3, 1.0);
  for (Eigen::Index v = 0; v < m.V.rows(); ++v)
    if (m.V(v, 1) > 0.55) m.V(v, 1) -= depth * (m.V(v, 1) - 0.55) / 0.45;
  return m;
}

}  // namespace

TEST_CASE("self-intersections equal CGAL PMP's self_intersections, folds, touching and coplanar faces included",
          "[validate][intersections][cgal]") {
  std::vector<std::pair<const char*, TriangleMesh>> cases;
  cases.push_back({"sphere", make_icosphere(3, 1.0)});
  cases.push_back({"dented through itself", dented_sphere(3.0)});
  cases.push_back({"dented to touch", dented_sphere(1.55)});
  // Snapped to a coarse grid: flat patches of coplanar faces, folds where
  // the snapping turned faces over.
  cases.push_back({"snapped 1/4", snapped(make_icosphere(2, 1.0), 0.25)});
  // Components that only touch: a face against a face (coplanar, partly
  // overlapping), an edge along a face, a corner on a face.
  const TriangleMesh unit = box({0, 0, 0}, {1, 1, 1});
  cases.push_back({"boxes face to face", joined(unit, box({1, 0.5, 0.25}, {2, 1.5, 1.25}))});
  cases.push_back({"boxes edge on face", joined(unit, box({1, 0.5, 0.5}, {2, 1.5, 1.5}))});
  TriangleMesh tetra;  // its apex on the box's face x = 1
  tetra.V.resize(4, 3);
  tetra.V << 1, 0.5, 0.5, 2, 0, 0, 2, 1, 0, 2, 0.5, 1;
  tetra.F.resize(4, 3);
  tetra.F << 0, 2, 1, 0, 3, 2, 0, 1, 3, 1, 2, 3;
  cases.push_back({"a corner on a face", joined(unit, tetra)});
  cases.push_back({"boxes overlapping", joined(unit, box({0.5, 0.5, 0.5}, {1.5, 1.5, 1.5}))});
  cases.push_back({"two spheres overlapping", joined(make_icosphere(3, 1.0), [] {
                     TriangleMesh m = make_icosphere(3, 1.0);
                     m.V.col(0).array() += 1.2;
                     return m;
                   }())});
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.04);
  TriangleMesh rough = make_icosphere(3, 1.0);
  for (Eigen::Index v = 0; v < rough.V.rows(); ++v)
    for (int k = 0; k < 3; ++k) rough.V(v, k) += noise(rng);
  cases.push_back({"rough", rough});
  int with_pairs = 0;
  for (const auto& [name, mesh] : cases) {
    INFO(name);
    // Ours skips faces with collinear corners (reported as degenerate);
    // CGAL's precondition excludes them: a fixture must have none.
    if (const int degenerate = degenerate_face_count(mesh); degenerate > 0) {
      FAIL_CHECK(name << " has " << degenerate << " degenerate faces: choose another fixture");
      continue;
    }
    const Pairs ours = validate::self_intersecting_face_pairs(mesh);
    CHECK(ours == cgal_self_intersections(mesh));
    with_pairs += !ours.empty();
  }
  CHECK(with_pairs >= 7);  // the fixtures really cross or touch
}

TEST_CASE("pairs between two meshes equal CGAL's exact triangle test, for validate and the frame verifier",
          "[validate][intersections][cgal]") {
  const TriangleMesh body = make_icosphere(3, 1.0);
  std::vector<std::pair<const char*, TriangleMesh>> garments;
  garments.push_back({"the body itself (every face touches)", body});
  TriangleMesh shifted = body;
  shifted.V.col(0).array() += 0.5;
  garments.push_back({"shifted half a radius", shifted});
  garments.push_back({"scaled by 1 + 1e-15", [&] {
                        TriangleMesh m = body;
                        m.V *= 1 + 1e-15;
                        return m;
                      }()});
  // Both snapped to one grid: exactly coplanar faces and vertices exactly on faces.
  const TriangleMesh body_snapped = snapped(make_icosphere(2, 1.0), 0.25);
  TriangleMesh up = body_snapped;
  up.V.col(1).array() += 0.25;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> angle(-3.0, 3.0);
  TriangleMesh turned = make_icosphere(2, 0.9);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(angle(rng), Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  turned.V = (turned.V * R.transpose()).eval();
  turned.V.col(2).array() += 0.3;
  int with_pairs = 0;
  for (const auto& [name, garment] : garments) {
    INFO(name);
    const Pairs reference = cgal_intersecting_pairs(body, garment);
    CHECK(validate::intersecting_face_pairs(body, garment) == reference);
    // The verifier lists (garment face, body face).
    Pairs swapped;
    for (const auto& [b, g] : reference) swapped.push_back({g, b});
    std::sort(swapped.begin(), swapped.end());
    const verify::FrameReport r = verify::verify_frame(body, garment);
    CHECK(r.intersecting_pairs == swapped);
    CHECK(PMP::do_intersect(cgal::to_surface_mesh(body), cgal::to_surface_mesh(garment)) == !reference.empty());
    with_pairs += !reference.empty();
  }
  for (const auto& [name, pair] : std::vector<std::pair<const char*, std::pair<TriangleMesh, TriangleMesh>>>{
           {"snapped spheres a grid step apart", {body_snapped, up}}, {"a turned sphere through the body", {body, turned}}}) {
    INFO(name);
    const auto& [a, b] = pair;
    const Pairs reference = cgal_intersecting_pairs(a, b);
    CHECK(validate::intersecting_face_pairs(a, b) == reference);
    CHECK(PMP::do_intersect(cgal::to_surface_mesh(a), cgal::to_surface_mesh(b)) == !reference.empty());
    with_pairs += !reference.empty();
  }
  CHECK(with_pairs >= 4);
}
