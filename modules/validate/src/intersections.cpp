// The exact-predicate intersection tests. CGAL's kernel and box intersection
// headers stay inside this file.
#include "tryon/validate/intersections.h"

#include "tryon/core/cgal_adapter.h"

#include <CGAL/box_intersection_d.h>
#include <CGAL/intersections.h>
#include <tbb/parallel_for.h>

#include <algorithm>

namespace tryon::validate {

namespace {

using cgal::Kernel;
using cgal::Point;
using cgal::Segment;
using cgal::Triangle;
using Box = CGAL::Box_intersection_d::Box_with_info_d<double, 3, int,
                                                      CGAL::Box_intersection_d::ID_FROM_BOX_ADDRESS>;

// Closed boxes of double coordinates are exact bounds of the triangles, so
// the broad phase never drops a touching pair.
CGAL::Bbox_3 face_box(const TriangleMesh& mesh, int f) {
  CGAL::Bbox_3 box;
  for (int k = 0; k < 3; ++k) {
    const auto row = mesh.V.row(mesh.F(f, k));
    box += CGAL::Bbox_3(row(0), row(1), row(2), row(0), row(1), row(2));
  }
  return box;
}

// Runs `test(pair)` on every candidate in parallel and keeps those that pass,
// sorted: the output does not depend on the thread count.
template <class Test>
std::vector<std::array<int, 2>> filter_pairs(std::vector<std::array<int, 2>> candidates, const Test& test) {
  std::sort(candidates.begin(), candidates.end());
  std::vector<char> keep(candidates.size(), 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, candidates.size(), 256),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t i = r.begin(); i != r.end(); ++i) keep[i] = test(candidates[i]) ? 1 : 0;
                    });
  std::vector<std::array<int, 2>> out;
  for (std::size_t i = 0; i < candidates.size(); ++i)
    if (keep[i]) out.push_back(candidates[i]);
  return out;
}

// Exact test of two faces of one mesh, ignoring what they share by index
// (the soup version of CGAL PMP's do_faces_intersect).
bool do_faces_of_soup_intersect(const TriangleMesh& mesh, int f, int g) {
  int fv[3] = {mesh.F(f, 0), mesh.F(f, 1), mesh.F(f, 2)};
  int gv[3] = {mesh.F(g, 0), mesh.F(g, 1), mesh.F(g, 2)};
  int shared = 0, fi = -1, gi = -1;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (fv[i] == gv[j]) {
        ++shared;
        if (fi < 0) {
          fi = i;
          gi = j;
        }
      }
  if (shared == 3) return false;  // duplicate face: reported as such, not here
  if (shared == 2) {
    // Shared edge (p, q); r opposite in f, s opposite in g. The faces meet
    // beyond the edge only if coplanar and folded onto each other.
    int r = -1, s = -1;
    for (int i = 0; i < 3; ++i)
      if (fv[i] != gv[0] && fv[i] != gv[1] && fv[i] != gv[2]) r = fv[i];
    for (int j = 0; j < 3; ++j)
      if (gv[j] != fv[0] && gv[j] != fv[1] && gv[j] != fv[2]) s = gv[j];
    int p = -1, q = -1;
    for (int i = 0; i < 3; ++i)
      if (fv[i] != r) (p < 0 ? p : q) = fv[i];
    const Point P = cgal::point(mesh, p), Q = cgal::point(mesh, q), R = cgal::point(mesh, r),
                S = cgal::point(mesh, s);
    return CGAL::coplanar(P, Q, R, S) && CGAL::coplanar_orientation(P, Q, R, S) == CGAL::POSITIVE;
  }
  if (shared == 1) {
    // Shared vertex: they meet elsewhere iff an opposite edge meets the other face.
    const Triangle tf = cgal::triangle(mesh, f), tg = cgal::triangle(mesh, g);
    const Segment sf(cgal::point(mesh, fv[(fi + 1) % 3]), cgal::point(mesh, fv[(fi + 2) % 3]));
    const Segment sg(cgal::point(mesh, gv[(gi + 1) % 3]), cgal::point(mesh, gv[(gi + 2) % 3]));
    return CGAL::do_intersect(tf, sg) || CGAL::do_intersect(tg, sf);
  }
  return CGAL::do_intersect(cgal::triangle(mesh, f), cgal::triangle(mesh, g));
}

bool is_degenerate(const Point& a, const Point& b, const Point& c) { return CGAL::collinear(a, b, c); }

// Exact test of two triangles that may be degenerate: a collinear triangle is
// the union of its edges, a triangle collapsed to a point is that point.
bool do_triangles_intersect(const Point (&a)[3], const Point (&b)[3]) {
  const bool da = is_degenerate(a[0], a[1], a[2]), db = is_degenerate(b[0], b[1], b[2]);
  if (!da && !db) return CGAL::do_intersect(Triangle(a[0], a[1], a[2]), Triangle(b[0], b[1], b[2]));
  if (da && db) {
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        const Point &p0 = a[i], &p1 = a[(i + 1) % 3], &q0 = b[j], &q1 = b[(j + 1) % 3];
        if (p0 == p1 && q0 == q1) {
          if (p0 == q0) return true;
        } else if (p0 == p1) {
          if (Segment(q0, q1).has_on(p0)) return true;
        } else if (q0 == q1) {
          if (Segment(p0, p1).has_on(q0)) return true;
        } else if (CGAL::do_intersect(Segment(p0, p1), Segment(q0, q1))) {
          return true;
        }
      }
    return false;
  }
  const Point(&tri)[3] = da ? b : a;
  const Point(&deg)[3] = da ? a : b;
  const Triangle t(tri[0], tri[1], tri[2]);
  for (int i = 0; i < 3; ++i) {
    const Point &p0 = deg[i], &p1 = deg[(i + 1) % 3];
    if (p0 == p1 ? t.has_on(p0) : CGAL::do_intersect(t, Segment(p0, p1))) return true;
  }
  return false;
}

}  // namespace

bool is_degenerate_face(const TriangleMesh& mesh, int f) {
  const int a = mesh.F(f, 0), b = mesh.F(f, 1), c = mesh.F(f, 2);
  if (a == b || b == c || c == a) return true;
  return is_degenerate(cgal::point(mesh, a), cgal::point(mesh, b), cgal::point(mesh, c));
}

std::vector<std::array<int, 2>> self_intersecting_face_pairs(const TriangleMesh& mesh) {
  std::vector<Box> boxes;
  boxes.reserve(mesh.num_faces());
  for (int f = 0; f < mesh.num_faces(); ++f)
    if (!is_degenerate_face(mesh, f)) boxes.emplace_back(face_box(mesh, f), f);
  std::vector<const Box*> pointers;
  pointers.reserve(boxes.size());
  for (const Box& b : boxes) pointers.push_back(&b);
  std::vector<std::array<int, 2>> candidates;
  CGAL::box_self_intersection_d(pointers.begin(), pointers.end(), [&](const Box* a, const Box* b) {
    candidates.push_back({std::min(a->info(), b->info()), std::max(a->info(), b->info())});
  });
  return filter_pairs(std::move(candidates), [&](const std::array<int, 2>& p) {
    return do_faces_of_soup_intersect(mesh, p[0], p[1]);
  });
}

std::vector<std::array<int, 2>> intersecting_face_pairs(const TriangleMesh& A, const TriangleMesh& B) {
  std::vector<Box> boxes_a, boxes_b;
  boxes_a.reserve(A.num_faces());
  boxes_b.reserve(B.num_faces());
  for (int f = 0; f < A.num_faces(); ++f) boxes_a.emplace_back(face_box(A, f), f);
  for (int f = 0; f < B.num_faces(); ++f) boxes_b.emplace_back(face_box(B, f), f);
  std::vector<const Box*> pa, pb;
  for (const Box& b : boxes_a) pa.push_back(&b);
  for (const Box& b : boxes_b) pb.push_back(&b);
  std::vector<std::array<int, 2>> candidates;
  CGAL::box_intersection_d(pa.begin(), pa.end(), pb.begin(), pb.end(),
                           [&](const Box* a, const Box* b) { candidates.push_back({a->info(), b->info()}); });
  return filter_pairs(std::move(candidates),
                      [&](const std::array<int, 2>& p) { return do_faces_intersect(A, p[0], B, p[1]); });
}

bool do_faces_intersect(const TriangleMesh& A, int fa, const TriangleMesh& B, int fb) {
  const Point ta[3] = {cgal::point(A, A.F(fa, 0)), cgal::point(A, A.F(fa, 1)), cgal::point(A, A.F(fa, 2))};
  const Point tb[3] = {cgal::point(B, B.F(fb, 0)), cgal::point(B, B.F(fb, 1)), cgal::point(B, B.F(fb, 2))};
  return do_triangles_intersect(ta, tb);
}

}  // namespace tryon::validate
