#include "tryon/bind/garment_binding.h"

#include "tryon/core/checksum.h"
#include "tryon/core/errors.h"
#include "tryon/core/geometry.h"

#include <nlohmann/json.hpp>
#include <tbb/parallel_for.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <algorithm>
#include <limits>

namespace tryon::bind {

namespace {

using Clock = std::chrono::steady_clock;

Eigen::Vector3d row(const MatrixX3dR& V, int i) { return V.row(i).transpose(); }

// Projection barycentrics and signed offset of p against triangle (a, b, c)
// with unit normal n (paper, section 4): p' = p - d n, p' = l1 a + l2 b + l3 c.
BoundTriangle project_onto_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                    const Eigen::Vector3d& c, int face) {
  BoundTriangle t;
  t.face = face;
  const Eigen::Vector3d n = triangle_normal(a, b, c);
  t.area0 = triangle_area(a, b, c);
  t.d = (p - a).dot(n);
  // Barycentrics of the projection by signed areas against N = e0 x e1: with
  // q = l2 e0 + l3 e1 + d n, (q x e1).N = l2 |N|^2 and (e0 x q).N = l3 |N|^2.
  // (The Gram-matrix form cancels to 0 on slivers of positive area.)
  // @pre |N| > 0: the caller excludes zero-area faces.
  const Eigen::Vector3d e0 = b - a, e1 = c - a, q = p - a;
  const Eigen::Vector3d N = e0.cross(e1);
  const double nn = N.squaredNorm();
  t.l2 = q.cross(e1).dot(N) / nn;
  t.l3 = e0.cross(q).dot(N) / nn;
  t.l1 = 1.0 - t.l2 - t.l3;
  return t;
}

}  // namespace

std::uint64_t mesh_checksum(const MatrixX3dR* V, const MatrixX3iR& F) {
  std::uint64_t h = kFnvOffset;
  if (V) h = fnv1a64_bytes(V->data(), sizeof(double) * static_cast<std::size_t>(V->size()), h);
  return fnv1a64_bytes(F.data(), sizeof(int) * static_cast<std::size_t>(F.size()), h);
}

GarmentBinding bind_garment_to_body(const TriangleMesh& body, const TriangleMesh& garment, const BindOptions& options,
                                    BindReport* report) {
  check_bind_options(options);
  check_mesh(body, "body");
  check_mesh(garment, "garment");
  if (body.num_faces() == 0) throw InvalidInput("body has no faces");
  if (garment.num_vertices() == 0) throw InvalidInput("garment has no vertices");

  // Zero-area faces cannot carry equation 1 (A0 = 0): they are never bound.
  std::vector<char> degenerate(body.num_faces(), 0);
  int num_degenerate = 0;
  for (int f = 0; f < body.num_faces(); ++f) {
    // (A face of positive area whose normal still rounds to zero would only
    // lose its offset term, never produce NaN.)
    const Eigen::Vector3d x1 = row(body.V, body.F(f, 0)), x2 = row(body.V, body.F(f, 1)), x3 = row(body.V, body.F(f, 2));
    // The same cross product the barycentrics divide by, and the area.
    const double nn = (x2 - x1).cross(x3 - x1).squaredNorm();
    if (!(nn > 0) || !std::isfinite(nn) || !(triangle_area(x1, x2, x3) > 0)) {
      degenerate[f] = 1;
      ++num_degenerate;
    }
  }
  if (num_degenerate == body.num_faces()) throw InvalidInput("body has only zero-area faces");

  const auto t0 = Clock::now();
  const auto index = spatial::make_nearest_triangles(body, options.spatial, &degenerate);
  const auto t1 = Clock::now();

  // A first search radius of a few triangle sizes lets every backend prune at
  // once; only when it holds fewer than m triangles is the full max used. The
  // m nearest within the small radius are the m nearest within max.
  double mean_edge = 0;
  for (int f = 0; f < body.num_faces(); ++f)
    mean_edge += (row(body.V, body.F(f, 0)) - row(body.V, body.F(f, 1))).norm();
  mean_edge /= body.num_faces();
  const double first_radius = std::min(options.max_distance, 3.0 * mean_edge);

  const int n = garment.num_vertices();
  std::vector<std::vector<BoundTriangle>> per_vertex(n);
  std::vector<char> fell_back(n, 0), on_surface(n, 0);
  tbb::parallel_for(tbb::blocked_range<int>(0, n, 64), [&](const tbb::blocked_range<int>& range) {
    std::vector<spatial::TriangleDistance> near;
    for (int v = range.begin(); v != range.end(); ++v) {
      const Eigen::Vector3d p = row(garment.V, v);
      index->query(p, options.max_triangles, first_radius, near);
      if (static_cast<int>(near.size()) < options.max_triangles && first_radius < options.max_distance)
        index->query(p, options.max_triangles, options.max_distance, near);
      if (near.empty()) {
        index->query(p, 1, std::numeric_limits<double>::infinity(), near);
        fell_back[v] = 1;
      }
      // Range filter: [min, max]; the nearest stays whatever its distance.
      std::vector<spatial::TriangleDistance> kept = {near.front()};
      for (std::size_t i = 1; i < near.size(); ++i)
        if (near[i].distance >= options.min_distance) kept.push_back(near[i]);
      std::vector<BoundTriangle>& terms = per_vertex[v];
      if (kept.front().distance == 0.0) {
        // On the surface: that triangle alone, weight 1 (1/0 would be undefined).
        kept.resize(1);
        on_surface[v] = 1;
      }
      double sum = 0;
      for (const auto& k : kept) sum += kept.size() == 1 ? 1.0 : 1.0 / k.distance;
      for (const auto& k : kept) {
        const int f = k.face;
        BoundTriangle t = project_onto_triangle(p, row(body.V, body.F(f, 0)), row(body.V, body.F(f, 1)),
                                                row(body.V, body.F(f, 2)), f);
        t.weight = (kept.size() == 1 ? 1.0 : 1.0 / k.distance) / sum;
        terms.push_back(t);
      }
    }
  });
  const auto t2 = Clock::now();

  GarmentBinding b;
  b.options = options;
  b.body_vertices = body.num_vertices();
  b.body_faces = body.num_faces();
  b.body_rest_checksum = mesh_checksum(&body.V, body.F);
  b.body_topology_checksum = mesh_checksum(nullptr, body.F);
  b.garment_faces = garment.F;
  b.offsets.resize(n + 1, 0);
  for (int v = 0; v < n; ++v) b.offsets[v + 1] = b.offsets[v] + static_cast<int>(per_vertex[v].size());
  b.terms.reserve(b.offsets[n]);
  for (const auto& t : per_vertex) b.terms.insert(b.terms.end(), t.begin(), t.end());
  if (report) {
    report->build_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
    report->query_ms = std::chrono::duration<double, std::milli>(t2 - t1).count();
    report->vertices = n;
    report->terms = static_cast<int>(b.terms.size());
    report->fell_back_to_nearest = static_cast<int>(std::count(fell_back.begin(), fell_back.end(), 1));
    report->on_surface = static_cast<int>(std::count(on_surface.begin(), on_surface.end(), 1));
    report->degenerate_body_faces = num_degenerate;
  }
  return b;
}

GarmentDeformer::GarmentDeformer(const GarmentBinding& binding, const MatrixX3iR& F_body)
    : body_vertices_(binding.body_vertices), offsets_(binding.offsets) {
  if (F_body.rows() != binding.body_faces || mesh_checksum(nullptr, F_body) != binding.body_topology_checksum)
    throw InvalidInput("the body's faces differ from those the binding was made on (" + std::to_string(F_body.rows()) +
                       " faces, binding: " + std::to_string(binding.body_faces) + ")");
  std::vector<int> slot_of_face(binding.body_faces, -1);
  coefficients_.reserve(binding.terms.size());
  for (const BoundTriangle& t : binding.terms) {
    if (t.face < 0 || t.face >= binding.body_faces) throw InvalidInput("binding term refers to face " + std::to_string(t.face));
    if (slot_of_face[t.face] < 0) {
      slot_of_face[t.face] = static_cast<int>(used_faces_.size());
      used_faces_.push_back(F_body.row(t.face).transpose());
    }
    const double wc = t.area0 > 0 ? t.weight * t.d / std::sqrt(t.area0) : 0.0;
    coefficients_.push_back({slot_of_face[t.face], t.weight * t.l1, t.weight * t.l2, t.weight * t.l3, wc});
  }
  scaled_normal_.resize(used_faces_.size());
}

void GarmentDeformer::deform(const MatrixX3dR& V_body, MatrixX3dR& V_garment) {
  if (V_body.rows() != body_vertices_)
    throw InvalidInput("deformed body has " + std::to_string(V_body.rows()) + " vertices, the binding was made for " +
                       std::to_string(body_vertices_));
  if (offsets_.empty()) throw InvalidInput("empty binding (no garment vertices)");
  const int n = static_cast<int>(offsets_.size()) - 1;
  if (V_garment.rows() != n) V_garment.resize(n, 3);
  // Per used face, once per frame: sqrt(A) n = sqrt(|c| / 2) c / |c| with
  // c = (x2 - x1) x (x3 - x2); zero for a face that collapsed (no NaN).
  const int faces = static_cast<int>(used_faces_.size());
  tbb::parallel_for(tbb::blocked_range<int>(0, faces, 1024), [&](const tbb::blocked_range<int>& r) {
    for (int s = r.begin(); s != r.end(); ++s) {
      const Eigen::Vector3i& f = used_faces_[s];
      const Eigen::Vector3d x1 = row(V_body, f(0)), x2 = row(V_body, f(1)), x3 = row(V_body, f(2));
      const Eigen::Vector3d c = (x2 - x1).cross(x3 - x2);
      const double len = c.norm();
      scaled_normal_[s] = len > 0 && std::isfinite(len) ? Eigen::Vector3d((std::sqrt(0.5 * len) / len) * c)
                                                          : Eigen::Vector3d::Zero();
    }
  });
  tbb::parallel_for(tbb::blocked_range<int>(0, n, 512), [&](const tbb::blocked_range<int>& r) {
    for (int v = r.begin(); v != r.end(); ++v) {
      Eigen::Vector3d p = Eigen::Vector3d::Zero();
      for (int k = offsets_[v]; k < offsets_[v + 1]; ++k) {
        const Coefficients& c = coefficients_[k];
        const Eigen::Vector3i& f = used_faces_[c.slot];
        p += c.wl1 * row(V_body, f(0)) + c.wl2 * row(V_body, f(1)) + c.wl3 * row(V_body, f(2)) +
             c.wc * scaled_normal_[c.slot];
      }
      V_garment.row(v) = p.transpose();
    }
  });
}

MatrixX3dR apply_binding(const GarmentBinding& binding, const TriangleMesh& deformed_body) {
  check_mesh(deformed_body, "deformed body");
  GarmentDeformer deformer(binding, deformed_body.F);
  MatrixX3dR V;
  deformer.deform(deformed_body.V, V);
  return V;
}

void check_bind_options(const BindOptions& o) {
  if (o.max_triangles < 1 || o.max_triangles > 64)
    throw InvalidInput("m (triangles per vertex) must be in [1, 64], got " + std::to_string(o.max_triangles));
  if (!(o.min_distance >= 0) || !std::isfinite(o.min_distance))
    throw InvalidInput("min distance must be a finite number >= 0, got " + std::to_string(o.min_distance));
  if (!(o.max_distance >= 0) || !std::isfinite(o.max_distance))
    throw InvalidInput("max distance must be a finite number >= 0, got " + std::to_string(o.max_distance));
  if (o.min_distance > o.max_distance)
    throw InvalidInput("min distance " + std::to_string(o.min_distance) + " is larger than max distance " +
                       std::to_string(o.max_distance));
  if (!(o.spatial.grid_stride >= 0) || !std::isfinite(o.spatial.grid_stride))
    throw InvalidInput("grid stride must be a finite number >= 0 (0: automatic), got " +
                       std::to_string(o.spatial.grid_stride));
}

BindOptions parse_bind_config(const nlohmann::json& j, const std::string& name, BindOptions b) {
  if (!j.is_object()) throw InvalidInput(name + ": expected a JSON object");
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& key = it.key();
    const nlohmann::json& value = it.value();
    auto number = [&]() {
      if (!value.is_number()) throw InvalidInput(name + ": key '" + key + "' must be a number");
      return value.get<double>();
    };
    if (key == "m") {
      if (!value.is_number_integer()) throw InvalidInput(name + ": key 'm' must be an integer");
      const long long m = value.get<long long>();
      if (m < 1 || m > 64) throw InvalidInput(name + ": m must be in [1, 64], got " + std::to_string(m));
      b.max_triangles = static_cast<int>(m);
    } else if (key == "min") {
      b.min_distance = number();
    } else if (key == "max") {
      b.max_distance = number();
    } else if (key == "grid_stride") {
      b.spatial.grid_stride = number();
    } else if (key == "backend") {
      if (!value.is_string()) throw InvalidInput(name + ": key 'backend' must be a string");
      b.spatial.backend = spatial::parse_backend(value.get<std::string>());
    } else {
      throw InvalidInput(name + ": unknown key '" + key + "' (expected m, min, max, backend, grid_stride)");
    }
  }
  try {
    check_bind_options(b);
  } catch (const InvalidInput& e) {
    throw InvalidInput(name + ": " + e.what());
  }
  return b;
}

}  // namespace tryon::bind
