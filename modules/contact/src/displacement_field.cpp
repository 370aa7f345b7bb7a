#include "displacement_field.h"

#include "tryon/core/geometry.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>

namespace tryon::contact::internal {

std::vector<int> ring_neighbourhood(const validate::SelfIntersectionTopology& topology, const std::vector<int>& seeds,
                                    int rings) {
  const std::vector<int>& start = topology.ring_start();
  const std::vector<int>& ring = topology.ring();
  std::vector<char> seen(start.size() - 1, 0);
  for (int v : seeds) seen[v] = 1;
  std::vector<int> front = seeds, out;
  for (int r = 0; r < rings && !front.empty(); ++r) {
    std::vector<int> next;
    for (int v : front)
      for (int i = start[v]; i < start[v + 1]; ++i)
        if (!seen[ring[i]]) {
          seen[ring[i]] = 1;
          next.push_back(ring[i]);
        }
    out.insert(out.end(), next.begin(), next.end());
    front = std::move(next);
  }
  std::sort(out.begin(), out.end());
  return out;
}

void smooth_displacement(const validate::SelfIntersectionTopology& topology, const std::vector<int>& free, int steps,
                         double lambda, std::vector<Vec3>& D) {
  const std::vector<int>& start = topology.ring_start();
  const std::vector<int>& ring = topology.ring();
  std::vector<Vec3> next(free.size());
  for (int step = 0; step < steps; ++step) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, free.size(), 256), [&](const auto& range) {
      for (std::size_t i = range.begin(); i != range.end(); ++i) {
        const int v = free[i];
        Vec3 mean = Vec3::Zero();
        for (int j = start[v]; j < start[v + 1]; ++j) mean += D[ring[j]];
        const int valence = start[v + 1] - start[v];
        next[i] = valence > 0 ? ((1 - lambda) * D[v] + lambda * mean / valence).eval() : D[v];
      }
    });
    for (std::size_t i = 0; i < free.size(); ++i) D[free[i]] = next[i];
  }
}

Vec3 smooth_normal_at(const TriangleMesh& mesh, const MatrixX3dR& N, int face, const Vec3& point) {
  const Vec3 a = mesh.V.row(mesh.F(face, 0)).transpose(), b = mesh.V.row(mesh.F(face, 1)).transpose(),
             c = mesh.V.row(mesh.F(face, 2)).transpose();
  const Vec3 bary = closest_point_on_triangle(point, a, b, c).barycentric;
  Vec3 n = Vec3::Zero();
  for (int k = 0; k < 3; ++k) n += bary(k) * N.row(mesh.F(face, k)).transpose();
  if (n.norm() > 1e-12) return n.normalized();
  return triangle_normal(a, b, c);
}

std::vector<double> facing_hits(const EmbreeScene& scene, const TriangleMesh& m, int skip, const Vec3& origin,
                                const Vec3& dir, const Vec3& n, double t_near, double t_far, int count) {
  std::vector<double> ts;
  for (const RayHit& h : scene.all_hits(origin, dir, t_near)) {
    if (h.t > t_far || static_cast<int>(ts.size()) >= count) break;
    if (m.F(h.face, 0) == skip || m.F(h.face, 1) == skip || m.F(h.face, 2) == skip) continue;
    const Vec3 nf = triangle_normal(m.V.row(m.F(h.face, 0)).transpose(), m.V.row(m.F(h.face, 1)).transpose(),
                                    m.V.row(m.F(h.face, 2)).transpose());
    if (nf.dot(n) < 0) ts.push_back(h.t);
  }
  return ts;
}

double first_facing_hit(const EmbreeScene& scene, const TriangleMesh& m, int skip, const Vec3& origin, const Vec3& dir,
                        const Vec3& n, double t_near, double t_far) {
  const std::vector<double> ts = facing_hits(scene, m, skip, origin, dir, n, t_near, t_far, 1);
  return ts.empty() ? -1 : ts.front();
}

}  // namespace tryon::contact::internal
