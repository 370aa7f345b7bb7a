#include "tryon/body/measure.h"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <unordered_map>
#include <vector>

namespace tryon::body {

namespace {

using Point2 = Eigen::Vector2d;

double cross(const Point2& o, const Point2& a, const Point2& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

// Andrew's monotone chain; perimeter of the hull.
double hull_perimeter(std::vector<Point2> pts) {
  if (pts.size() < 2) return 0;
  std::sort(pts.begin(), pts.end(), [](const Point2& a, const Point2& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  std::vector<Point2> hull(2 * pts.size());
  std::size_t k = 0;
  for (const Point2& p : pts) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p) <= 0) --k;
    hull[k++] = p;
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  hull.resize(k - 1);
  double perimeter = 0;
  for (std::size_t i = 0; i < hull.size(); ++i) perimeter += (hull[(i + 1) % hull.size()] - hull[i]).norm();
  return perimeter;
}

}  // namespace

HorizontalSlice slice_horizontal(const TriangleMesh& mesh, double y) {
  HorizontalSlice out;
  std::unordered_map<std::uint64_t, int> edge_point;  // crossed edge -> point index
  std::vector<Point2> points;
  std::vector<int> parent;
  auto find = [&](int v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  auto point_on = [&](int p, int q) {
    const std::uint64_t key = static_cast<std::uint64_t>(std::min(p, q)) * 0x100000000ull + static_cast<std::uint64_t>(std::max(p, q));
    auto it = edge_point.find(key);
    if (it != edge_point.end()) return it->second;
    const double yp = mesh.V(p, 1), yq = mesh.V(q, 1);
    const double t = (y - yp) / (yq - yp);
    points.emplace_back(mesh.V(p, 0) + t * (mesh.V(q, 0) - mesh.V(p, 0)), mesh.V(p, 2) + t * (mesh.V(q, 2) - mesh.V(p, 2)));
    parent.push_back(static_cast<int>(parent.size()));
    const int id = static_cast<int>(points.size()) - 1;
    edge_point.emplace(key, id);
    return id;
  };
  for (int f = 0; f < mesh.num_faces(); ++f) {
    int crossing[2];
    int n = 0;
    for (int c = 0; c < 3; ++c) {
      const int p = mesh.F(f, c), q = mesh.F(f, (c + 1) % 3);
      if ((mesh.V(p, 1) >= y) != (mesh.V(q, 1) >= y)) crossing[n++] = point_on(p, q);
    }
    if (n == 2) {
      const int r0 = find(crossing[0]), r1 = find(crossing[1]);
      if (r0 != r1) parent[std::max(r0, r1)] = std::min(r0, r1);
    }
  }
  out.num_points = static_cast<int>(points.size());
  for (int i = 0; i < out.num_points; ++i) out.num_loops += find(i) == i;
  if (!points.empty()) {
    out.min_x = out.max_x = points[0].x();
    for (const Point2& p : points) {
      out.min_x = std::min(out.min_x, p.x());
      out.max_x = std::max(out.max_x, p.x());
    }
  }
  out.hull_perimeter = hull_perimeter(std::move(points));
  return out;
}

double horizontal_girth(const TriangleMesh& mesh, double y) { return slice_horizontal(mesh, y).hull_perimeter; }

double mesh_height(const TriangleMesh& mesh) { return mesh.V.col(1).maxCoeff() - mesh.V.col(1).minCoeff(); }

}  // namespace tryon::body
