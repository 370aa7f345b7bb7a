// The exact-predicate intersection tests: a uniform-grid broad phase over
// face boxes, a static floating-point filter that rejects most candidates
// exactly, and CGAL's exact predicates for the rest. CGAL's kernel headers
// stay inside this file.
#include "tryon/validate/intersections.h"

#include "tryon/core/cgal_adapter.h"
#include "tryon/core/errors.h"
#include "tryon/core/orientation_filter.h"
#include "face_box_grid.h"
#include "vertex_stars.h"

#include <CGAL/intersections.h>
#include <tbb/parallel_for.h>
#include <tbb/scalable_allocator.h>

#include <algorithm>
#include <iterator>
#include <memory>
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <utility>

namespace tryon::validate {

namespace {

using cgal::Kernel;
using cgal::Point;
using cgal::Segment;
using cgal::Triangle;
bool are_faces_certainly_apart(const TriangleMesh& A, int fa, const TriangleMesh& B, int fb);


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
    // Static filter first: certainly not coplanar means apart (most pairs of a surface).
    if (orientation_if_certain(mesh.V.row(p).data(), mesh.V.row(q).data(), mesh.V.row(r).data(),
                               mesh.V.row(s).data()) != 0)
      return false;
    const Point P = cgal::point(mesh, p), Q = cgal::point(mesh, q), R = cgal::point(mesh, r),
                S = cgal::point(mesh, s);
    return CGAL::coplanar(P, Q, R, S) && CGAL::coplanar_orientation(P, Q, R, S) == CGAL::POSITIVE;
  }
  if (shared == 1) {
    // Shared vertex: they meet elsewhere iff an opposite edge meets the other face.
    // Static filter first: an opposite edge whose two ends are certainly
    // strictly on one side of the other face's plane cannot meet that face.
    auto edge_certainly_off = [&](const int* tri, const int* other, int o0) {
      const double* a = mesh.V.row(tri[0]).data();
      const double* b = mesh.V.row(tri[1]).data();
      const double* c = mesh.V.row(tri[2]).data();
      const int s0 = orientation_if_certain(a, b, c, mesh.V.row(other[(o0 + 1) % 3]).data());
      return s0 != 0 && orientation_if_certain(a, b, c, mesh.V.row(other[(o0 + 2) % 3]).data()) == s0;
    };
    if (edge_certainly_off(fv, gv, gi) && edge_certainly_off(gv, fv, fi)) return false;
    const Triangle tf = cgal::triangle(mesh, f), tg = cgal::triangle(mesh, g);
    const Segment sf(cgal::point(mesh, fv[(fi + 1) % 3]), cgal::point(mesh, fv[(fi + 2) % 3]));
    const Segment sg(cgal::point(mesh, gv[(gi + 1) % 3]), cgal::point(mesh, gv[(gi + 2) % 3]));
    return CGAL::do_intersect(tf, sg) || CGAL::do_intersect(tg, sf);
  }
  if (are_faces_certainly_apart(mesh, f, mesh, g)) return false;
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

// Exact rejection by the static filter: all three corners of one face
// certainly strictly on one side of the other's plane. Most broad-phase
// candidates end here; the rest go to CGAL's exact test.
bool are_faces_certainly_apart(const TriangleMesh& A, int fa, const TriangleMesh& B, int fb) {
  const double* a[3] = {A.V.row(A.F(fa, 0)).data(), A.V.row(A.F(fa, 1)).data(), A.V.row(A.F(fa, 2)).data()};
  const double* b[3] = {B.V.row(B.F(fb, 0)).data(), B.V.row(B.F(fb, 1)).data(), B.V.row(B.F(fb, 2)).data()};
  auto one_side = [](const double* const* plane, const double* const* pts) {
    const int s0 = orientation_if_certain(plane[0], plane[1], plane[2], pts[0]);
    if (s0 == 0) return false;
    return orientation_if_certain(plane[0], plane[1], plane[2], pts[1]) == s0 &&
           orientation_if_certain(plane[0], plane[1], plane[2], pts[2]) == s0;
  };
  return one_side(b, a) || one_side(a, b);
}

// For each query face q of `Q` (in parallel, in blocks), the faces of the
// grid's mesh whose boxes overlap q's and that pass `test(q, g)`; results
// concatenated in query order, each query's hits sorted: deterministic.
template <class Test>
std::vector<std::array<int, 2>> grid_pairs(const internal::FaceBoxGrid& grid, const TriangleMesh& Q, const Test& test) {
  const int n = Q.num_faces();
  const int block = 256;
  const int blocks = (n + block - 1) / block;
  std::vector<std::vector<std::array<int, 2>>> found(blocks);
  tbb::parallel_for(0, blocks, [&](int b) {
    std::vector<int> candidates;
    for (int q = b * block; q < std::min(n, (b + 1) * block); ++q) {
      grid.overlapping(internal::face_box(Q, q), candidates);
      for (int g : candidates)
        if (test(q, g)) found[b].push_back({q, g});
    }
  });
  std::vector<std::array<int, 2>> out;
  for (const auto& f : found) out.insert(out.end(), f.begin(), f.end());
  return out;
}

// True when query face f shares a corner with g whose star is certified
// (vertex_stars.h): then they cannot intersect beyond what they share.
bool share_certified_corner(const TriangleMesh& mesh, const std::vector<char>& certified, int f, int g) {
  for (int i = 0; i < 3; ++i) {
    const int v = mesh.F(f, i);
    if (certified[v] && (v == mesh.F(g, 0) || v == mesh.F(g, 1) || v == mesh.F(g, 2))) return true;
  }
  return false;
}

// --- broad phase of self_intersecting_face_pairs ---------------------------
//
// A uniform grid, every face registered in the cells its box covers, and each
// pair of faces of a cell tested only in the cell that holds the low corner
// of the intersection of their boxes: every overlapping pair is met exactly
// once (that corner lies in both boxes, so in a cell both are registered in;
// the cell map is monotone), without sorting candidate lists. A cell with
// many faces (the fine parts of a body: face, fingers, toes) is split in
// eight at its middle, recursively, with the same rule inside it (the split
// map x >= middle is monotone too): a pair is tested in the leaf that holds
// its low corner.
//
// Its per-call arrays (megabytes for a body) come from TBB's scalable
// allocator, which keeps freed large blocks for the next call: with the
// system allocator each call mapped fresh pages, and their page faults were
// a sixth of a MakeHuman body's test. Elements are default-initialised
// (left as they are for plain types): every buffer here is written before
// it is read, so zero-filling megabytes first would be wasted.
template <class T>
struct DefaultInitScalableAllocator : tbb::scalable_allocator<T> {
  template <class U>
  struct rebind {
    using other = DefaultInitScalableAllocator<U>;
  };
  DefaultInitScalableAllocator() = default;
  template <class U>
  DefaultInitScalableAllocator(const DefaultInitScalableAllocator<U>&) noexcept {}
  template <class U>
  void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};
template <class T>
using Buffer = std::vector<T, DefaultInitScalableAllocator<T>>;

// Box of a face as floats rounded outward: a float overlap is implied by the
// double one, so no overlapping pair is lost; the extra candidates go to the
// exact test.
struct FloatBox {
  float lo[3], hi[3];
};

FloatBox outward_float_box(const internal::FaceBox& b) {
  // Rounded to nearest, then one float step outward where that went inward;
  // widening by a relative 2^-22 plus a tiny absolute term does the step
  // without nextafter (finite coordinates far from the float range's ends).
  FloatBox r;
  for (int k = 0; k < 3; ++k) {
    const double l = b.lo(k), h = b.hi(k);
    r.lo[k] = static_cast<float>(l - (std::abs(l) * 0x1p-22 + 1e-38));
    r.hi[k] = static_cast<float>(h + (std::abs(h) * 0x1p-22 + 1e-38));
    if (!(static_cast<double>(r.lo[k]) <= l)) r.lo[k] = -HUGE_VALF;  // NaN or out of float range: no pruning
    if (!(static_cast<double>(r.hi[k]) >= h)) r.hi[k] = HUGE_VALF;
  }
  return r;
}

// What a member copies of its face (one record per face, so that filling
// the cells reads one cache line per member).
struct MemberSource {
  FloatBox box;
  int corner[3];
  unsigned char certified_corners;  // bit k: corner k's star is certified
};

constexpr int kMaxCellLevels = 5;  // 3 bits of CellMembers::starts per level
constexpr int kCellLeafSize = 128;  // split a cell with more faces than this

// The faces of a range of cells, in cell order, as a structure of arrays, so
// the pair loop reads them in sequence and vectorises:
//  - the float box;
//  - starts: bit 3 * level + axis says the face's box starts in this cell's
//    range on that axis at that subdivision level. A pair of a cell is its own
//    iff at every level and on every axis one of the two starts there (both
//    start at or before it): (starts_f | starts_g) has all bits of the levels;
//  - the face's corners and which of them have certified stars.
struct CellMembers {
  Buffer<int> face;
  std::array<Buffer<float>, 3> lo, hi;
  std::array<Buffer<int>, 3> corner;
  Buffer<unsigned char> certified_corners;
  Buffer<std::uint16_t> starts;

  void resize(std::size_t n) {
    face.resize(n);
    for (int k = 0; k < 3; ++k) {
      lo[k].resize(n);
      hi[k].resize(n);
      corner[k].resize(n);
    }
    certified_corners.resize(n);
    starts.resize(n);
  }
  // Member i: face f, whose float box, corners and certified corners are
  // `source`, with these start bits.
  void set(int i, int f, const MemberSource& source, std::uint16_t starts_here) {
    face[i] = f;
    for (int k = 0; k < 3; ++k) {
      lo[k][i] = source.box.lo[k];
      hi[k][i] = source.box.hi[k];
      corner[k][i] = source.corner[k];
    }
    certified_corners[i] = source.certified_corners;
    starts[i] = starts_here;
  }
  // Copy of member j of `from` as member i, with more start bits.
  void copy(int i, const CellMembers& from, int j, std::uint16_t more_starts) {
    face[i] = from.face[j];
    for (int k = 0; k < 3; ++k) {
      lo[k][i] = from.lo[k][j];
      hi[k][i] = from.hi[k][j];
      corner[k][i] = from.corner[k][j];
    }
    certified_corners[i] = from.certified_corners[j];
    starts[i] = static_cast<std::uint16_t>(from.starts[j] | more_starts);
  }
};

struct SelfIntersectionBroadPhase {
  const TriangleMesh& mesh;
  const Buffer<internal::FaceBox>& box;
  const std::vector<char>& certified;

  // The pairs of members [first, end) of `m` whose boxes overlap, that this
  // cell owns and that share no certified corner, through the exact test.
  void pairs_of_leaf(const CellMembers& m, int first, int end, int level, std::vector<std::array<int, 2>>& out) const {
    const auto all_levels = static_cast<std::uint16_t>((1u << (3 * (level + 1))) - 1);
    Buffer<unsigned char> candidate(static_cast<std::size_t>(end - first));  // row i writes (i, end) before reading it
    unsigned char* __restrict o = candidate.data() - first;
    const float* __restrict lx = m.lo[0].data();
    const float* __restrict ly = m.lo[1].data();
    const float* __restrict lz = m.lo[2].data();
    const float* __restrict hx = m.hi[0].data();
    const float* __restrict hy = m.hi[1].data();
    const float* __restrict hz = m.hi[2].data();
    const std::uint16_t* __restrict starts = m.starts.data();
    const int* __restrict c0 = m.corner[0].data();
    const int* __restrict c1 = m.corner[1].data();
    const int* __restrict c2 = m.corner[2].data();
    for (int i = first; i < end; ++i) {
      const float lxi = lx[i], lyi = ly[i], lzi = lz[i], hxi = hx[i], hyi = hy[i], hzi = hz[i];
      const std::uint16_t si = starts[i];
      // The corners of face i whose stars are certified (-1 matches no corner):
      // a pair that shares one is skipped (vertex_stars.h).
      int v[3];
      for (int k = 0; k < 3; ++k) v[k] = (m.certified_corners[i] >> k) & 1 ? m.corner[k][i] : -1;
      const int v0 = v[0], v1 = v[1], v2 = v[2];
      // Candidates: boxes overlap, the pair is this cell's, no certified
      // corner shared. Computed for the whole row without branches (it
      // vectorises); then the few set entries are visited.
      for (int j = i + 1; j < end; ++j) {
        const bool shares = (c0[j] == v0) | (c1[j] == v0) | (c2[j] == v0) | (c0[j] == v1) | (c1[j] == v1) |
                            (c2[j] == v1) | (c0[j] == v2) | (c1[j] == v2) | (c2[j] == v2);
        o[j] = static_cast<unsigned char>((lx[j] <= hxi) & (hx[j] >= lxi) & (ly[j] <= hyi) & (hy[j] >= lyi) &
                                          (lz[j] <= hzi) & (hz[j] >= lzi) & ((si | starts[j]) == all_levels) &
                                          !shares);
      }
      const int f = m.face[i];
      for (int j = i + 1; j < end; ++j) {
        if (j + 8 <= end) {  // most of the row is zero: skip it eight at a time
          std::uint64_t word;
          std::memcpy(&word, o + j, sizeof word);
          if (word == 0) {
            j += 7;
            continue;
          }
        }
        if (!o[j]) continue;
        const int g = m.face[j];
        const int a = std::min(f, g), b = std::max(f, g);
        if (do_faces_of_soup_intersect(mesh, a, b)) out.push_back({a, b});
      }
    }
  }

  // Members [first, end) of `m`, registered in a cell of bounds [lo, hi] at
  // `level`: a leaf, or split in eight at the middle.
  void pairs_of_cell(const CellMembers& m, int first, int end, const Eigen::Array3d& lo, const Eigen::Array3d& hi,
                     int level, std::vector<std::array<int, 2>>& out) const {
    if (end - first <= kCellLeafSize || level + 1 == kMaxCellLevels) return pairs_of_leaf(m, first, end, level, out);
    const Eigen::Array3d mid = 0.5 * (lo + hi);
    // Per member, its child range on each axis (0..1) from its double box.
    auto child_range = [&](int i, int k, int& c0, int& c1) {
      const internal::FaceBox& b = box[m.face[i]];
      c0 = b.lo(k) >= mid(k) ? 1 : 0;
      c1 = b.hi(k) >= mid(k) ? 1 : 0;
    };
    int child_start[9] = {0};
    for (int i = first; i < end; ++i) {
      int r[3][2];
      for (int k = 0; k < 3; ++k) child_range(i, k, r[k][0], r[k][1]);
      for (int z = r[2][0]; z <= r[2][1]; ++z)
        for (int y = r[1][0]; y <= r[1][1]; ++y)
          for (int x = r[0][0]; x <= r[0][1]; ++x) ++child_start[4 * z + 2 * y + x + 1];
    }
    for (int c = 0; c < 8; ++c) child_start[c + 1] += child_start[c];
    CellMembers children;
    children.resize(static_cast<std::size_t>(child_start[8]));
    int fill[8];
    std::copy(child_start, child_start + 8, fill);
    const int shift = 3 * (level + 1);
    for (int i = first; i < end; ++i) {
      int r[3][2];
      for (int k = 0; k < 3; ++k) child_range(i, k, r[k][0], r[k][1]);
      for (int z = r[2][0]; z <= r[2][1]; ++z)
        for (int y = r[1][0]; y <= r[1][1]; ++y)
          for (int x = r[0][0]; x <= r[0][1]; ++x) {
            const auto starts = static_cast<std::uint16_t>(((x == r[0][0]) | (y == r[1][0]) << 1 | (z == r[2][0]) << 2)
                                                           << shift);
            children.copy(fill[4 * z + 2 * y + x]++, m, i, starts);
          }
    }
    for (int c = 0; c < 8; ++c) {
      if (child_start[c + 1] - child_start[c] < 2) continue;
      const int x = c & 1, y = (c >> 1) & 1, z = c >> 2;
      const Eigen::Array3d clo(x ? mid(0) : lo(0), y ? mid(1) : lo(1), z ? mid(2) : lo(2));
      const Eigen::Array3d chi(x ? hi(0) : mid(0), y ? hi(1) : mid(1), z ? hi(2) : mid(2));
      pairs_of_cell(children, child_start[c], child_start[c + 1], clo, chi, level + 1, out);
    }
  }
};

}  // namespace

bool is_degenerate_face(const TriangleMesh& mesh, int f) {
  const int a = mesh.F(f, 0), b = mesh.F(f, 1), c = mesh.F(f, 2);
  if (a == b || b == c || c == a) return true;
  // Collinear iff collinear in all three coordinate projections: a certain
  // nonzero 2D orientation in any of them settles it without CGAL.
  const double *p = mesh.V.row(a).data(), *q = mesh.V.row(b).data(), *r = mesh.V.row(c).data();
  for (int k = 0; k < 3; ++k) {
    const int u = (k + 1) % 3, w = (k + 2) % 3;
    if (orientation_2d_if_certain(p[u], p[w], q[u], q[w], r[u], r[w]) != 0) return false;
  }
  return is_degenerate(cgal::point(mesh, a), cgal::point(mesh, b), cgal::point(mesh, c));
}

bool do_faces_intersect(const TriangleMesh& A, int fa, const TriangleMesh& B, int fb) {
  if (are_faces_certainly_apart(A, fa, B, fb)) return false;
  const Point ta[3] = {cgal::point(A, A.F(fa, 0)), cgal::point(A, A.F(fa, 1)), cgal::point(A, A.F(fa, 2))};
  const Point tb[3] = {cgal::point(B, B.F(fb, 0)), cgal::point(B, B.F(fb, 1)), cgal::point(B, B.F(fb, 2))};
  return do_triangles_intersect(ta, tb);
}

SelfIntersectionTopology::SelfIntersectionTopology(const MatrixX3iR& F, int num_vertices)
    : stars_(std::make_shared<const internal::VertexStars>(F, num_vertices)) {}

SelfIntersectionTopology::SelfIntersectionTopology(const TriangleMesh& mesh)
    : SelfIntersectionTopology(mesh.F, mesh.num_vertices()) {}

const std::vector<int>& SelfIntersectionTopology::ring_start() const { return stars_->ring_start; }
const std::vector<int>& SelfIntersectionTopology::ring() const { return stars_->ring; }

bool SelfIntersectionTopology::is_topology_of(const TriangleMesh& mesh) const {
  return static_cast<int>(stars_->kind.size()) == mesh.num_vertices() && stars_->F.rows() == mesh.F.rows() &&
         stars_->F == mesh.F;
}

bool do_mesh_faces_intersect(const TriangleMesh& mesh, int f, int g) { return do_faces_of_soup_intersect(mesh, f, g); }

namespace {
void check_topology(const TriangleMesh& mesh, const SelfIntersectionTopology& topology) {
  if (!topology.is_topology_of(mesh))
    throw InvalidInput("self-intersection test: the topology was built for other faces or another vertex count (" +
                       std::to_string(topology.stars().F.rows()) + " faces, " +
                       std::to_string(topology.stars().kind.size()) + " vertices; the mesh has " +
                       std::to_string(mesh.num_faces()) + " faces, " + std::to_string(mesh.num_vertices()) +
                       " vertices)");
}
}  // namespace

std::vector<std::array<int, 2>> self_intersecting_face_pairs(const TriangleMesh& mesh) {
  return self_intersecting_face_pairs(mesh, SelfIntersectionTopology(mesh));
}

std::vector<std::array<int, 2>> self_intersecting_face_pairs(const TriangleMesh& mesh,
                                                             const SelfIntersectionTopology& topology) {
  check_topology(mesh, topology);
  const int n = mesh.num_faces();
  if (n < 2) return {};
  std::vector<char> degenerate(n);
  Buffer<internal::FaceBox> box(n);
  tbb::parallel_for(0, n, [&](int f) {
    degenerate[f] = is_degenerate_face(mesh, f) ? 1 : 0;
    box[f] = internal::face_box(mesh, f);
  });
  const std::vector<char> certified = internal::certified_vertex_stars(mesh, topology.stars(), degenerate);
  const SelfIntersectionBroadPhase broad_phase{mesh, box, certified};
  // Top-level grid: cell side three times the mean largest box side (cells that
  // hold many small faces are subdivided, see pairs_of_cell).
  Eigen::Array3d lo = box[0].lo, hi = box[0].hi;
  double mean_side = 0;
  for (const auto& b : box) {
    lo = lo.min(b.lo);
    hi = hi.max(b.hi);
    mean_side += (b.hi - b.lo).maxCoeff();
  }
  const Eigen::Array3d extent = (hi - lo).max(1e-300);
  double h = std::max(3 * mean_side / n, extent.maxCoeff() * 1e-6);
  if (!(h > 0) || !std::isfinite(h)) h = 1.0;
  auto cells_for = [&] { return ((extent / h).floor() + 1.0).eval(); };
  while (cells_for().prod() > 8.0 * n + 64) h *= 1.25;
  const Eigen::Array3d counts = cells_for();
  const int dims[3] = {static_cast<int>(counts(0)), static_cast<int>(counts(1)), static_cast<int>(counts(2))};
  const double inv_h = 1 / h;  // x -> floor((x - lo) * inv_h) is monotone, as the rule needs
  auto cell_id = [&](int x, int y, int z) { return (static_cast<std::size_t>(z) * dims[1] + y) * dims[0] + x; };
  const std::size_t num_cells = static_cast<std::size_t>(dims[0]) * dims[1] * dims[2];
  // Registration: each face's cell range in parallel; counting per cell,
  // prefix sums and the fill in one thread, in face order (atomic counters
  // cost more than the whole serial pass: two increments per registration).
  // Faces within a cell are then in ascending order: deterministic.
  Buffer<std::array<int, 3>> cell_lo(static_cast<std::size_t>(n)), cell_hi(static_cast<std::size_t>(n));
  auto for_cells_of = [&](int f, const auto& visit) {
    for (int z = cell_lo[f][2]; z <= cell_hi[f][2]; ++z)
      for (int y = cell_lo[f][1]; y <= cell_hi[f][1]; ++y)
        for (int x = cell_lo[f][0]; x <= cell_hi[f][0]; ++x) visit(x, y, z);
  };
  tbb::parallel_for(0, n, [&](int f) {
    if (degenerate[f]) return;
    for (int k = 0; k < 3; ++k) {
      auto cell = [&](double x) {
        const double c = std::floor((x - lo(k)) * inv_h);
        return static_cast<int>(std::clamp(c, 0.0, static_cast<double>(dims[k] - 1)));
      };
      cell_lo[f][k] = cell(box[f].lo(k));
      cell_hi[f][k] = cell(box[f].hi(k));
    }
  });
  Buffer<int> start(num_cells + 1, 0);
  for (int f = 0; f < n; ++f)
    if (!degenerate[f]) for_cells_of(f, [&](int x, int y, int z) { ++start[cell_id(x, y, z) + 1]; });
  for (std::size_t c = 1; c <= num_cells; ++c) start[c] += start[c - 1];
  // Each registration is one packed word (face, start bits); then the
  // members' arrays are gathered in order from per-face records.
  Buffer<int> fill(start.begin(), start.end() - 1);
  Buffer<std::uint64_t> registration(static_cast<std::size_t>(start.back()));
  for (int f = 0; f < n; ++f) {
    if (degenerate[f]) continue;
    for_cells_of(f, [&](int x, int y, int z) {
      const auto starts = static_cast<std::uint64_t>((x == cell_lo[f][0]) | (y == cell_lo[f][1]) << 1 |
                                                     (z == cell_lo[f][2]) << 2);
      registration[fill[cell_id(x, y, z)]++] = static_cast<std::uint64_t>(f) << 16 | starts;
    });
  }
  Buffer<MemberSource> source(static_cast<std::size_t>(n));
  tbb::parallel_for(0, n, [&](int f) {
    MemberSource& r = source[f];
    r.box = outward_float_box(box[f]);
    r.certified_corners = 0;
    for (int k = 0; k < 3; ++k) {
      r.corner[k] = mesh.F(f, k);
      r.certified_corners |= static_cast<unsigned char>(certified[mesh.F(f, k)] << k);
    }
  });
  CellMembers members;
  members.resize(registration.size());
  tbb::parallel_for(std::size_t(0), registration.size(), [&](std::size_t i) {
    const int f = static_cast<int>(registration[i] >> 16);
    members.set(static_cast<int>(i), f, source[f], static_cast<std::uint16_t>(registration[i] & 0xffff));
  });
  const int cells = static_cast<int>(num_cells);
  const int block = 512;
  const int blocks = (cells + block - 1) / block;
  std::vector<std::vector<std::array<int, 2>>> found(static_cast<std::size_t>(blocks));
  tbb::parallel_for(0, blocks, [&](int bl) {
    for (int c = bl * block; c < std::min(cells, (bl + 1) * block); ++c) {
      if (start[c + 1] - start[c] < 2) continue;
      const Eigen::Array3d corner(c % dims[0], (c / dims[0]) % dims[1], c / (dims[0] * dims[1]));
      broad_phase.pairs_of_cell(members, start[c], start[c + 1], lo + h * corner, lo + h * (corner + 1), 0, found[bl]);
    }
  });
  std::vector<std::array<int, 2>> out;
  for (const auto& v : found) out.insert(out.end(), v.begin(), v.end());
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<std::array<int, 2>> self_intersecting_face_pairs(const TriangleMesh& mesh, const std::vector<int>& faces) {
  return self_intersecting_face_pairs(mesh, SelfIntersectionTopology(mesh), faces);
}

std::vector<std::array<int, 2>> self_intersecting_face_pairs(const TriangleMesh& mesh,
                                                             const SelfIntersectionTopology& topology,
                                                             const std::vector<int>& faces) {
  check_topology(mesh, topology);
  const int nf = mesh.num_faces();
  std::vector<char> is_query(static_cast<std::size_t>(nf), 0);
  std::vector<int> queries;
  for (int f : faces) {
    if (f < 0 || f >= nf) throw InvalidInput("face " + std::to_string(f) + " out of range");
    if (!is_query[f]) queries.push_back(f);
    is_query[f] = 1;
  }
  std::sort(queries.begin(), queries.end());
  // Drop degenerate queries (skipped, as in the full test); certify the
  // stars of the rest's corners (every pair with a query shares only those).
  std::vector<char> degenerate(static_cast<std::size_t>(nf), 0), certified(mesh.num_vertices(), 0);
  for (int f : queries) degenerate[f] = is_degenerate_face(mesh, f) ? 1 : 0;
  queries.erase(std::remove_if(queries.begin(), queries.end(), [&](int f) { return degenerate[f] != 0; }),
                queries.end());
  if (queries.empty()) return {};
  internal::FaceBox around = internal::face_box(mesh, queries[0]);
  for (int f : queries) {
    const internal::FaceBox b = internal::face_box(mesh, f);
    around = {around.lo.min(b.lo), around.hi.max(b.hi)};
  }
  std::vector<int> corners;
  for (int f : queries)
    for (int k = 0; k < 3; ++k) corners.push_back(mesh.F(f, k));
  std::sort(corners.begin(), corners.end());
  corners.erase(std::unique(corners.begin(), corners.end()), corners.end());
  // The certificate of a corner needs its star's degenerate flags.
  const internal::VertexStars& stars = topology.stars();
  for (int v : corners)
    for (int j = stars.start[v]; j < stars.start[v + 1]; ++j) degenerate[stars.face[j]] = is_degenerate_face(mesh, stars.face[j]);
  for (int v : corners) certified[v] = internal::is_vertex_star_certified(mesh, stars, degenerate, v) ? 1 : 0;
  // A grid over the queries, and every face of the mesh near them looked up
  // in it: the cost is the queries' plus one box per face.
  const internal::FaceBoxGrid grid(mesh, queries);
  const int block = 1024;
  const int blocks = (nf + block - 1) / block;
  std::vector<std::vector<std::array<int, 2>>> found(static_cast<std::size_t>(blocks));
  tbb::parallel_for(0, blocks, [&](int bl) {
    std::vector<int> near;
    for (int g = bl * block; g < std::min(nf, (bl + 1) * block); ++g) {
      // A degenerate query was dropped from the queries; as a partner it is
      // skipped too, as the full test skips it.
      if (is_query[g] && degenerate[g]) continue;
      const internal::FaceBox bg = internal::face_box(mesh, g);
      if (!internal::boxes_overlap(bg, around)) continue;
      grid.overlapping(bg, near);
      bool g_degenerate_known = is_query[g] != 0, g_degenerate = false;
      for (int f : near) {
        // A pair of two queries is found once, from its larger face.
        if (f == g || (is_query[g] && g < f)) continue;
        if (share_certified_corner(mesh, certified, f, g)) continue;
        if (!g_degenerate_known) {
          g_degenerate = is_degenerate_face(mesh, g);
          g_degenerate_known = true;
        }
        if (g_degenerate) break;
        if (do_faces_of_soup_intersect(mesh, f, g)) found[bl].push_back({std::min(f, g), std::max(f, g)});
      }
    }
  });
  std::vector<std::array<int, 2>> out;
  for (const auto& f : found) out.insert(out.end(), f.begin(), f.end());
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<std::array<int, 2>> self_intersecting_face_pairs_after_moving(const TriangleMesh& mesh,
                                                                          const SelfIntersectionTopology& topology,
                                                                          const std::vector<std::array<int, 2>>& before,
                                                                          const std::vector<char>& moved) {
  if (static_cast<int>(moved.size()) != mesh.num_vertices())
    throw InvalidInput("self_intersecting_face_pairs_after_moving: " + std::to_string(moved.size()) +
                       " flags for " + std::to_string(mesh.num_vertices()) + " vertices");
  std::vector<char> changed_face(static_cast<std::size_t>(mesh.num_faces()), 0);
  std::vector<int> faces;
  for (int f = 0; f < mesh.num_faces(); ++f)
    if (moved[mesh.F(f, 0)] || moved[mesh.F(f, 1)] || moved[mesh.F(f, 2)]) {
      changed_face[f] = 1;
      faces.push_back(f);
    }
  std::vector<std::array<int, 2>> kept, next;
  for (const auto& pr : before)
    if (!changed_face[pr[0]] && !changed_face[pr[1]]) kept.push_back(pr);
  if (faces.empty()) return kept;
  const std::vector<std::array<int, 2>> fresh = self_intersecting_face_pairs(mesh, topology, faces);
  std::merge(kept.begin(), kept.end(), fresh.begin(), fresh.end(), std::back_inserter(next));
  next.erase(std::unique(next.begin(), next.end()), next.end());
  return next;
}

std::vector<std::array<int, 2>> intersecting_face_pairs(const TriangleMesh& A, const TriangleMesh& B) {
  const internal::FaceBoxGrid grid(B);
  return grid_pairs(grid, A, [&](int a, int b) { return do_faces_intersect(A, a, B, b); });
}

}  // namespace tryon::validate
