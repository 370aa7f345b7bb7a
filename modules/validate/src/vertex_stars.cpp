// Vertex-star certificates (vertex_stars.h has the argument).
#include "vertex_stars.h"

#include "tryon/core/errors.h"
#include "tryon/core/orientation_filter.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace tryon::validate::internal {

namespace {
// Stars larger than this (non-manifold hubs) are left to the exact test:
// the topology check below is quadratic in the star's size.
constexpr int kMaxStar = 64;
constexpr double kPi = 3.14159265358979323846;
// Bound on the float error of a path's angle sum: each angle is off by a few
// units in the last place (differences, products, atan2), at most kMaxStar of them.
constexpr double kAngleSumSlack = 1e-9;

// Step 1 for the link edges a[j] -> b[j] of one vertex.
VertexStars::Kind link_kind(const int* a, const int* b, int m) {
  if (m > kMaxStar) return VertexStars::kNotCertifiable;
  // Starts distinct, ends distinct; next[j]: the edge that starts where j ends.
  int next[kMaxStar];
  int path_ends = 0;
  for (int j = 0; j < m; ++j) {
    next[j] = -1;
    for (int k = 0; k < m; ++k) {
      if (k != j && (a[k] == a[j] || b[k] == b[j])) return VertexStars::kNotCertifiable;
      if (a[k] == b[j]) next[j] = k;
    }
    path_ends += next[j] < 0;
  }
  if (path_ends > 1) return VertexStars::kNotCertifiable;
  // next is injective, so the edges form disjoint paths and cycles: one path
  // or one cycle iff following next from the path's start (the edge nobody
  // precedes), or from any edge of a cycle, visits all m.
  int at = 0;
  if (path_ends == 1) {
    std::vector<char> has_predecessor(static_cast<std::size_t>(m), 0);
    for (int j = 0; j < m; ++j)
      if (next[j] >= 0) has_predecessor[next[j]] = 1;
    while (has_predecessor[at]) ++at;
  }
  int visited = 0;
  for (int j = at; j >= 0 && visited <= m; j = next[j]) {
    ++visited;
    if (path_ends == 0 && next[j] == at) break;
  }
  if (visited != m) return VertexStars::kNotCertifiable;
  return path_ends == 0 ? VertexStars::kCycle : VertexStars::kPath;
}
}  // namespace

VertexStars::VertexStars(const MatrixX3iR& faces, int num_vertices) : F(faces) {
  const int nf = static_cast<int>(F.rows());
  start.assign(static_cast<std::size_t>(num_vertices) + 1, 0);
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const int v = F(f, k);
      if (v < 0 || v >= num_vertices)
        throw InvalidInput("face " + std::to_string(f) + " has vertex index " + std::to_string(v) + " out of range");
      ++start[v + 1];
    }
  for (int v = 0; v < num_vertices; ++v) start[v + 1] += start[v];
  face.resize(static_cast<std::size_t>(start.back()));
  a.resize(face.size());
  b.resize(face.size());
  kind.assign(static_cast<std::size_t>(num_vertices), kNotCertifiable);
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      // Face (v, a, b) in its own orientation; a face that uses v twice gets
      // a == v or b == v, which step 1 refuses below.
      const int i = fill[F(f, k)]++;
      face[i] = f;
      a[i] = F(f, (k + 1) % 3);
      b[i] = F(f, (k + 2) % 3);
    }
  ring_start.assign(static_cast<std::size_t>(num_vertices) + 1, 0);
  ring.reserve(face.size() + 8);
  for (int v = 0; v < num_vertices; ++v) {
    const std::size_t first = ring.size();
    for (int j = start[v]; j < start[v + 1]; ++j) {
      if (a[j] != v) ring.push_back(a[j]);
      if (b[j] != v) ring.push_back(b[j]);
    }
    std::sort(ring.begin() + static_cast<std::ptrdiff_t>(first), ring.end());
    ring.erase(std::unique(ring.begin() + static_cast<std::ptrdiff_t>(first), ring.end()), ring.end());
    ring_start[v + 1] = static_cast<int>(ring.size());
  }
  tbb::parallel_for(0, num_vertices, [&](int v) {
    const int first = start[v], m = start[v + 1] - first;
    for (int j = first; j < first + m; ++j)
      if (a[j] == v || b[j] == v || a[j] == b[j]) return;
    kind[v] = link_kind(a.data() + first, b.data() + first, m);
  });
}

bool is_vertex_star_certified(const TriangleMesh& mesh, const VertexStars& stars, const std::vector<char>& degenerate,
                              int v) {
  const VertexStars::Kind kind = static_cast<VertexStars::Kind>(stars.kind[v]);
  if (kind == VertexStars::kNotCertifiable) return false;
  const int first = stars.start[v], end = stars.start[v + 1];
  for (int j = first; j < end; ++j)
    if (degenerate[stars.face[j]]) return false;
  // 2. Projection along the axis the star's summed normal points along most.
  const double* p = mesh.V.row(v).data();
  double normal[3] = {0, 0, 0};
  for (int j = first; j < end; ++j) {
    const double* q = mesh.V.row(stars.a[j]).data();
    const double* r = mesh.V.row(stars.b[j]).data();
    const double e[3] = {q[0] - p[0], q[1] - p[1], q[2] - p[2]}, g[3] = {r[0] - p[0], r[1] - p[1], r[2] - p[2]};
    normal[0] += e[1] * g[2] - e[2] * g[1];
    normal[1] += e[2] * g[0] - e[0] * g[2];
    normal[2] += e[0] * g[1] - e[1] * g[0];
  }
  int axis = 0;
  for (int k = 1; k < 3; ++k)
    if (std::abs(normal[k]) > std::abs(normal[axis])) axis = k;
  if (!(normal[axis] != 0)) return false;
  // (e_u, e_w, e_axis) is right-handed, so a face whose normal points along
  // +e_axis projects counter-clockwise.
  const int u = (axis + 1) % 3, w = (axis + 2) % 3;
  const int sign = normal[axis] > 0 ? 1 : -1;
  double angle_sum = 0;
  int turns = 0;
  for (int j = first; j < end; ++j) {
    const double* q = mesh.V.row(stars.a[j]).data();
    const double* r = mesh.V.row(stars.b[j]).data();
    if (orientation_2d_if_certain(p[u], p[w], q[u], q[w], r[u], r[w]) != sign) return false;
    if (kind == VertexStars::kCycle) {
      // 3. A cycle: the half-open sectors [a, b) tile the circle k times;
      // count those that hold the direction +e_u. With the sector under pi
      // and turning from a to b, that is a at or below v's line and b above
      // it (in the turning sense); the comparisons of doubles are exact.
      const bool a_below = sign > 0 ? q[w] <= p[w] : q[w] >= p[w];
      const bool b_above = sign > 0 ? r[w] > p[w] : r[w] < p[w];
      turns += a_below && b_above;
    } else {
      // 3. A path: the angles at v, in (0, pi); the float sum is off by far
      // less than kAngleSumSlack. (The same expression as the filter's
      // determinant, so its sign is right.)
      const double qu = q[u] - p[u], qw = q[w] - p[w], ru = r[u] - p[u], rw = r[w] - p[w];
      angle_sum += std::atan2(sign * (qu * rw - qw * ru), qu * ru + qw * rw);
    }
  }
  // One turn around v (a cycle), or less than one (a path).
  return kind == VertexStars::kCycle ? turns == 1 : angle_sum < 2 * kPi - kAngleSumSlack;
}

std::vector<char> certified_vertex_stars(const TriangleMesh& mesh, const VertexStars& stars,
                                         const std::vector<char>& degenerate) {
  std::vector<char> certified(static_cast<std::size_t>(mesh.num_vertices()), 0);
  tbb::parallel_for(0, mesh.num_vertices(),
                    [&](int v) { certified[v] = is_vertex_star_certified(mesh, stars, degenerate, v) ? 1 : 0; });
  return certified;
}

}  // namespace tryon::validate::internal
