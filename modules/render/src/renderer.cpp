#include "tryon/render/renderer.h"

#include "tryon/core/embree_device.h"
#include "tryon/core/errors.h"
#include "tryon/core/geometry.h"

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <string>

namespace tryon::render {

SceneMesh make_scene_mesh(const TriangleMesh& mesh, const Eigen::Vector3d& colour) {
  SceneMesh m;
  m.V = mesh.V;
  m.F = mesh.F;
  m.N = mesh.N;
  m.colour = colour;
  return m;
}

void paint_faces(SceneMesh& mesh, const std::vector<int>& faces, const Eigen::Vector3d& colour) {
  for (int f : faces)
    if (f < 0 || f >= mesh.F.rows())
      throw InvalidInput("paint_faces: face " + std::to_string(f) + " out of range, mesh has " +
                         std::to_string(mesh.F.rows()) + " faces");
  if (mesh.face_colours.rows() != mesh.F.rows()) {
    mesh.face_colours.resize(mesh.F.rows(), 3);
    mesh.face_colours.rowwise() = mesh.colour.transpose();
  }
  for (int f : faces) mesh.face_colours.row(f) = colour.transpose();
}

Eigen::Vector3d skin_colour() { return {0.87, 0.74, 0.64}; }

Eigen::Vector3d cloth_colour(int i) {
  static const std::array<Eigen::Vector3d, 6> palette = {
      Eigen::Vector3d{0.20, 0.38, 0.65},  // blue
      Eigen::Vector3d{0.30, 0.30, 0.33},  // charcoal
      Eigen::Vector3d{0.25, 0.55, 0.40},  // green
      Eigen::Vector3d{0.85, 0.62, 0.20},  // ochre
      Eigen::Vector3d{0.50, 0.32, 0.60},  // purple
      Eigen::Vector3d{0.15, 0.55, 0.60},  // teal
  };
  const int n = static_cast<int>(palette.size());
  return palette[static_cast<std::size_t>(((i % n) + n) % n)];
}

Eigen::Vector3d penetration_colour() { return {0.90, 0.05, 0.05}; }

const char* to_string(View view) {
  switch (view) {
    case View::Front: return "front";
    case View::ThreeQuarter: return "three-quarter";
    case View::Side: return "side";
    case View::Back: return "back";
  }
  return "?";
}

View parse_view(const std::string& name) {
  for (View v : {View::Front, View::ThreeQuarter, View::Side, View::Back})
    if (name == to_string(v)) return v;
  throw InvalidInput("unknown view '" + name + "' (expected front, three-quarter, side or back)");
}

namespace {

constexpr double kPi = 3.14159265358979323846;
// Linear-colour difference between neighbouring pixels above which a pixel is
// anti-aliased (about 8 steps of 255 in the mid tones).
constexpr float kEdgeThreshold = 0.02f;

// Right-handed camera basis: w points from the target to the eye, r to the
// right of the picture, u up in the picture.
struct Basis {
  Eigen::Vector3d r, u, w;
};

Basis camera_basis(const Camera& c) {
  const Eigen::Vector3d w = c.eye - c.target;
  if (!(w.norm() > 0)) throw InvalidInput("camera: eye and target coincide");
  Basis b;
  b.w = w.normalized();
  const Eigen::Vector3d r = c.up.cross(b.w);
  if (!(r.norm() > 1e-12 * c.up.norm())) throw InvalidInput("camera: up is parallel to the view direction");
  b.r = r.normalized();
  b.u = b.w.cross(b.r);
  return b;
}

void check_camera(const Camera& c) {
  for (const Eigen::Vector3d* v : {&c.eye, &c.target, &c.up})
    if (!v->allFinite()) throw InvalidInput("camera: non-finite eye, target or up");
  if (c.projection == Projection::Perspective &&
      !(c.vertical_fov_degrees > 0 && c.vertical_fov_degrees < 180))
    throw InvalidInput("camera: vertical_fov_degrees " + std::to_string(c.vertical_fov_degrees) +
                       " outside (0, 180)");
  if (c.projection == Projection::Orthographic && !(c.ortho_height > 0 && std::isfinite(c.ortho_height)))
    throw InvalidInput("camera: ortho_height " + std::to_string(c.ortho_height) + " must be > 0");
}

}  // namespace

Eigen::AlignedBox3d bounding_box(const std::vector<SceneMesh>& meshes) {
  Eigen::AlignedBox3d box;
  box.setEmpty();
  for (const SceneMesh& m : meshes)
    for (Eigen::Index i = 0; i < m.V.rows(); ++i) box.extend(m.V.row(i).transpose());
  if (box.isEmpty()) throw InvalidInput("bounding_box: no vertices in any mesh");
  return box;
}

Camera fit_camera(const Eigen::AlignedBox3d& box, double aspect, const CameraFit& fit) {
  if (box.isEmpty() || !box.min().allFinite() || !box.max().allFinite())
    throw InvalidInput("fit_camera: empty or non-finite box");
  if (!(aspect > 0 && std::isfinite(aspect))) throw InvalidInput("fit_camera: aspect " + std::to_string(aspect) + " must be > 0");
  if (!(fit.margin >= 1 && std::isfinite(fit.margin))) throw InvalidInput("fit_camera: margin " + std::to_string(fit.margin) + " must be >= 1");
  if (!(fit.elevation_degrees > -90 && fit.elevation_degrees < 90))
    throw InvalidInput("fit_camera: elevation_degrees " + std::to_string(fit.elevation_degrees) + " outside (-90, 90)");
  if (fit.projection == Projection::Perspective && !(fit.vertical_fov_degrees > 0 && fit.vertical_fov_degrees < 180))
    throw InvalidInput("fit_camera: vertical_fov_degrees " + std::to_string(fit.vertical_fov_degrees) + " outside (0, 180)");

  double azimuth = 0;  // about +y, from +z toward +x
  switch (fit.view) {
    case View::Front: azimuth = 0; break;
    case View::ThreeQuarter: azimuth = 35; break;
    case View::Side: azimuth = 90; break;
    case View::Back: azimuth = 180; break;
  }
  const double a = azimuth * kPi / 180, e = fit.elevation_degrees * kPi / 180;
  const Eigen::Vector3d w(std::sin(a) * std::cos(e), std::sin(e), std::cos(a) * std::cos(e));
  const Eigen::Vector3d centre = box.center();
  Camera cam;
  cam.projection = fit.projection;
  cam.vertical_fov_degrees = fit.vertical_fov_degrees;
  cam.up = Eigen::Vector3d::UnitY();
  cam.target = centre;
  cam.eye = centre + w;  // provisional, for the basis
  const Basis b = camera_basis(cam);

  // Every corner c, in camera coordinates relative to the centre (x, y, z with
  // z toward the eye), must satisfy |x| <= (D - z) tan(h/2) / margin and
  // |y| <= (D - z) tan(v/2) / margin at eye distance D.
  const double diagonal = box.diagonal().norm();
  const double tv = std::tan(0.5 * fit.vertical_fov_degrees * kPi / 180), th = tv * aspect;
  double distance = 0, half_w = 0, half_h = 0, max_z = 0;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d rel = box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(k)) - centre;
    const double x = rel.dot(b.r), y = rel.dot(b.u), z = rel.dot(b.w);
    distance = std::max({distance, z + fit.margin * std::abs(x) / th, z + fit.margin * std::abs(y) / tv});
    half_w = std::max(half_w, std::abs(x));
    half_h = std::max(half_h, std::abs(y));
    max_z = std::max(max_z, z);
  }
  if (fit.projection == Projection::Perspective) {
    cam.eye = centre + std::max(distance, 1e-9 + max_z) * w;
  } else {
    cam.ortho_height = std::max(2 * fit.margin * std::max(half_h, half_w / aspect), 1e-12 * (1 + diagonal));
    cam.eye = centre + (max_z + diagonal + 1e-9) * w;
  }
  return cam;
}

void check_render_options(const RenderOptions& o) {
  auto fail = [](const std::string& what) { throw InvalidInput("render options: " + what); };
  if (o.width < 1 || o.width > 16384) fail("width " + std::to_string(o.width) + " outside [1, 16384]");
  if (o.height < 1 || o.height > 16384) fail("height " + std::to_string(o.height) + " outside [1, 16384]");
  if (o.supersampling < 1 || o.supersampling > 8) fail("supersampling " + std::to_string(o.supersampling) + " outside [1, 8]");
  if (o.ao_samples < 0 || o.ao_samples > 1024) fail("ao_samples " + std::to_string(o.ao_samples) + " outside [0, 1024]");
  if (!(o.ao_radius > 0 && o.ao_radius <= 1)) fail("ao_radius " + std::to_string(o.ao_radius) + " outside (0, 1]");
  for (double v : {o.ambient, o.key_light, o.fill_light})
    if (!(v >= 0 && v <= 4)) fail("light intensity " + std::to_string(v) + " outside [0, 4]");
  if (!(o.back_face_factor >= 0 && o.back_face_factor <= 1)) fail("back_face_factor outside [0, 1]");
  for (const Eigen::Vector3d* c : {&o.background_top, &o.background_bottom})
    if (!(c->minCoeff() >= 0 && c->maxCoeff() <= 1)) fail("background colour outside [0, 1]");
}

namespace {

float srgb_to_linear(double c) { return static_cast<float>(tryon::srgb_to_linear(c)); }

// Linear [0, 1] to an 8-bit sRGB value through a 4096-entry table (the
// quantisation step of the table is below half an 8-bit step everywhere
// except the darkest values, where it is at most one).
class SrgbEncoder {
 public:
  SrgbEncoder() {
    for (int i = 0; i < kSize; ++i) {
      const double c = static_cast<double>(i) / (kSize - 1);
      const double s = linear_to_srgb(c);
      table_[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(std::lround(std::clamp(s, 0.0, 1.0) * 255));
    }
  }
  std::uint8_t operator()(float linear) const {
    const float c = std::clamp(linear, 0.0f, 1.0f);
    return table_[static_cast<std::size_t>(c * (kSize - 1) + 0.5f)];
  }

 private:
  static constexpr int kSize = 4096;
  std::array<std::uint8_t, kSize> table_{};
};

// Radical inverse in base 2 (Van der Corput), for the Hammersley set.
float radical_inverse_2(unsigned i) {
  i = (i << 16u) | (i >> 16u);
  i = ((i & 0x55555555u) << 1u) | ((i & 0xAAAAAAAAu) >> 1u);
  i = ((i & 0x33333333u) << 2u) | ((i & 0xCCCCCCCCu) >> 2u);
  i = ((i & 0x0F0F0F0Fu) << 4u) | ((i & 0xF0F0F0F0u) >> 4u);
  i = ((i & 0x00FF00FFu) << 8u) | ((i & 0xFF00FF00u) >> 8u);
  return static_cast<float>(i) * 2.3283064365386963e-10f;
}

// Orthonormal basis around a unit n without branches on the sign of n.z
// (Duff et al. 2017, "Building an orthonormal basis, revisited", listing 3).
void orthonormal_basis(const Eigen::Vector3f& n, Eigen::Vector3f& t, Eigen::Vector3f& s) {
  const float sign = std::copysign(1.0f, n.z());
  const float a = -1.0f / (sign + n.z());
  const float b = n.x() * n.y() * a;
  t = Eigen::Vector3f(1.0f + sign * n.x() * n.x() * a, sign * b, -sign * n.x());
  s = Eigen::Vector3f(b, sign + n.y() * n.y() * a, -n.y());
}

struct PreparedMesh {
  std::vector<float> N;           // #V * 3 unit vertex normals
  std::vector<float> face_albedo; // #F * 3 linear, or empty
  Eigen::Vector3f albedo;         // linear
};

void vertex_normals(const SceneMesh& m, std::vector<float>& out) {
  const Eigen::Index nv = m.V.rows();
  out.assign(static_cast<std::size_t>(3 * nv), 0.0f);
  if (m.N.rows() == nv && nv > 0) {
    for (Eigen::Index i = 0; i < nv; ++i) {
      const Eigen::Vector3d n = m.N.row(i).transpose();
      const double len = n.norm();
      for (int k = 0; k < 3; ++k) out[static_cast<std::size_t>(3 * i + k)] = static_cast<float>(len > 0 ? n[k] / len : 0);
    }
    return;
  }
  const MatrixX3dR N = tryon::vertex_normals(m.V, m.F);  // area-weighted, a serial sum
  for (Eigen::Index i = 0; i < nv; ++i)
    for (int k = 0; k < 3; ++k) out[static_cast<std::size_t>(3 * i + k)] = static_cast<float>(N(i, k));
}

void check_scene_mesh(const SceneMesh& m, std::size_t index) {
  const std::string what = "render: mesh " + std::to_string(index);
  const Eigen::Index nv = m.V.rows();
  if (!m.V.allFinite()) throw InvalidInput(what + " has a non-finite vertex coordinate");
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      if (m.F(f, k) < 0 || m.F(f, k) >= nv)
        throw InvalidInput(what + ": face " + std::to_string(f) + " uses vertex " + std::to_string(m.F(f, k)) +
                           ", mesh has " + std::to_string(nv));
  if (m.N.rows() != 0 && m.N.rows() != nv)
    throw InvalidInput(what + ": " + std::to_string(m.N.rows()) + " normals for " + std::to_string(nv) + " vertices");
  if (m.face_colours.rows() != 0 && m.face_colours.rows() != m.F.rows())
    throw InvalidInput(what + ": " + std::to_string(m.face_colours.rows()) + " face colours for " +
                       std::to_string(m.F.rows()) + " faces");
  if (!(m.colour.minCoeff() >= 0 && m.colour.maxCoeff() <= 1)) throw InvalidInput(what + ": colour outside [0, 1]");
  if (m.face_colours.rows() > 0 && !(m.face_colours.minCoeff() >= 0 && m.face_colours.maxCoeff() <= 1))
    throw InvalidInput(what + ": a face colour is outside [0, 1]");
}

RTCRay make_ray(const Eigen::Vector3f& o, const Eigen::Vector3f& d, float t_near, float t_far) {
  RTCRay r;
  r.org_x = o.x();
  r.org_y = o.y();
  r.org_z = o.z();
  r.dir_x = d.x();
  r.dir_y = d.y();
  r.dir_z = d.z();
  r.tnear = t_near;
  r.tfar = t_far;
  r.time = 0.0f;
  r.mask = 0xFFFFFFFFu;
  r.id = 0;
  r.flags = 0;
  return r;
}

}  // namespace

struct Renderer::Impl {
  RTCDevice device = nullptr;  // the process-wide device (core/embree_device.h)
  SrgbEncoder encode;
};

namespace {

// The scene's lifetime within one render call.
struct SceneHandle {
  RTCScene scene = nullptr;
  ~SceneHandle() {
    if (scene) rtcReleaseScene(scene);
  }
};

}  // namespace

Renderer::Renderer(const RenderOptions& options) : impl_(std::make_unique<Impl>()), options_(options) {
  check_render_options(options_);
  impl_->device = shared_embree_device();
}

Renderer::~Renderer() = default;

Image Renderer::render(const std::vector<SceneMesh>& meshes, const Camera& camera) const {
  check_camera(camera);
  const Basis basis = camera_basis(camera);
  for (std::size_t i = 0; i < meshes.size(); ++i) check_scene_mesh(meshes[i], i);
  const RenderOptions& o = options_;

  // Scene: one Embree geometry per non-empty mesh, its geometry id the mesh index.
  SceneHandle handle;
  handle.scene = rtcNewScene(impl_->device);
  rtcSetSceneFlags(handle.scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(handle.scene, RTC_BUILD_QUALITY_MEDIUM);
  Eigen::AlignedBox3d box;
  box.setEmpty();
  std::vector<PreparedMesh> prepared(meshes.size());
  for (std::size_t i = 0; i < meshes.size(); ++i) {
    const SceneMesh& m = meshes[i];
    if (m.V.rows() == 0 || m.F.rows() == 0) continue;
    for (Eigen::Index v = 0; v < m.V.rows(); ++v) box.extend(m.V.row(v).transpose());
    RTCGeometry geom = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    // Embree-owned buffers come with the tail padding its 16-byte loads need.
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                           3 * sizeof(float), static_cast<size_t>(m.V.rows())));
    auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                              3 * sizeof(unsigned), static_cast<size_t>(m.F.rows())));
    if (!vb || !ib) {
      rtcReleaseGeometry(geom);
      throw_if_embree_failed(impl_->device, "Embree buffer allocation");
      throw SolverError("Embree: buffer allocation failed");
    }
    for (Eigen::Index v = 0; v < m.V.rows(); ++v)
      for (int k = 0; k < 3; ++k) vb[3 * v + k] = static_cast<float>(m.V(v, k));
    for (Eigen::Index f = 0; f < m.F.rows(); ++f)
      for (int k = 0; k < 3; ++k) ib[3 * f + k] = static_cast<unsigned>(m.F(f, k));
    rtcCommitGeometry(geom);
    rtcAttachGeometryByID(handle.scene, geom, static_cast<unsigned>(i));
    rtcReleaseGeometry(geom);  // the scene holds its own reference

    PreparedMesh& p = prepared[i];
    vertex_normals(m, p.N);
    p.albedo = Eigen::Vector3f(srgb_to_linear(m.colour.x()), srgb_to_linear(m.colour.y()), srgb_to_linear(m.colour.z()));
    if (m.face_colours.rows() > 0) {
      p.face_albedo.resize(static_cast<std::size_t>(3 * m.F.rows()));
      for (Eigen::Index f = 0; f < m.F.rows(); ++f)
        for (int k = 0; k < 3; ++k) p.face_albedo[static_cast<std::size_t>(3 * f + k)] = srgb_to_linear(m.face_colours(f, k));
    }
  }
  rtcCommitScene(handle.scene);
  throw_if_embree_failed(impl_->device, "Embree scene build");
  const RTCScene scene = handle.scene;

  // Ambient occlusion per vertex: fraction of ao_samples cosine-weighted
  // directions (Hammersley points mapped to the hemisphere by Malley's method)
  // that leave the radius unoccluded. The ray starts a little off the surface
  // so the vertex's own faces do not count. Computed on first use, so only
  // vertices of visible faces pay (a garment hides most of the body). The
  // value is a pure function of the vertex, so whichever thread computes it
  // first stores the same number: the picture does not depend on the order.
  const float diagonal = box.isEmpty() ? 1.0f : static_cast<float>(box.diagonal().norm());
  const float ao_radius = static_cast<float>(o.ao_radius) * diagonal;
  const float offset = 2e-4f * diagonal;
  std::vector<Eigen::Vector3f> directions(static_cast<std::size_t>(o.ao_samples));
  for (int k = 0; k < o.ao_samples; ++k) {
    const float u1 = (static_cast<float>(k) + 0.5f) / static_cast<float>(o.ao_samples), u2 = radical_inverse_2(static_cast<unsigned>(k));
    const float r = std::sqrt(u1), phi = 2.0f * static_cast<float>(kPi) * u2;
    directions[static_cast<std::size_t>(k)] =
        Eigen::Vector3f(r * std::cos(phi), r * std::sin(phi), std::sqrt(std::max(0.0f, 1.0f - u1)));
  }
  std::vector<std::unique_ptr<std::atomic<float>[]>> ao_cache(meshes.size());
  for (std::size_t i = 0; i < meshes.size(); ++i) {
    const auto nv = static_cast<std::size_t>(meshes[i].V.rows());
    ao_cache[i] = std::make_unique<std::atomic<float>[]>(nv);
    for (std::size_t v = 0; v < nv; ++v) ao_cache[i][v].store(-1.0f, std::memory_order_relaxed);
  }
  auto vertex_ao = [&](std::size_t g, int v, RTCIntersectContext& context) {
    std::atomic<float>& slot = ao_cache[g][static_cast<std::size_t>(v)];
    const float cached = slot.load(std::memory_order_relaxed);
    if (cached >= 0) return cached;
    const PreparedMesh& p = prepared[g];
    const Eigen::Vector3f n(p.N[static_cast<std::size_t>(3 * v)], p.N[static_cast<std::size_t>(3 * v + 1)],
                            p.N[static_cast<std::size_t>(3 * v + 2)]);
    float value = 1.0f;
    if (!directions.empty() && n.squaredNorm() > 0) {
      Eigen::Vector3f t, b;
      orthonormal_basis(n, t, b);
      const Eigen::Vector3f origin = meshes[g].V.row(v).transpose().cast<float>() + offset * n;
      int open = 0;
      for (const Eigen::Vector3f& d : directions) {
        RTCRay ray = make_ray(origin, d.x() * t + d.y() * b + d.z() * n, 0.0f, ao_radius);
        rtcOccluded1(scene, &context, &ray);
        if (ray.tfar >= 0) ++open;  // Embree sets tfar to -inf on a hit
      }
      value = static_cast<float>(open) / static_cast<float>(directions.size());
    }
    slot.store(value, std::memory_order_relaxed);
    return value;
  };

  // Lights fixed in the camera frame: key from the upper left in front, fill from the right.
  const Eigen::Vector3f r = basis.r.cast<float>(), u = basis.u.cast<float>(), w = basis.w.cast<float>();
  const Eigen::Vector3f key = (-0.45f * r + 0.55f * u + 0.70f * w).normalized();
  const Eigen::Vector3f fill = (0.80f * r + 0.05f * u + 0.60f * w).normalized();
  const Eigen::Vector3f bg_top(srgb_to_linear(o.background_top.x()), srgb_to_linear(o.background_top.y()),
                               srgb_to_linear(o.background_top.z()));
  const Eigen::Vector3f bg_bottom(srgb_to_linear(o.background_bottom.x()), srgb_to_linear(o.background_bottom.y()),
                                  srgb_to_linear(o.background_bottom.z()));

  const bool is_perspective = camera.projection == Projection::Perspective;
  const double aspect = static_cast<double>(o.width) / o.height;
  const float half_h = static_cast<float>(is_perspective ? std::tan(0.5 * camera.vertical_fov_degrees * kPi / 180)
                                                         : 0.5 * camera.ortho_height);
  const float half_w = static_cast<float>(half_h * aspect);
  const Eigen::Vector3f eye = camera.eye.cast<float>();

  // The linear colour seen through image-plane point (px, py) in [-1, 1]^2.
  auto shade = [&](float px, float py, RTCIntersectContext& primary, RTCIntersectContext& occlusion) -> Eigen::Vector3f {
    Eigen::Vector3f origin, dir;
    if (is_perspective) {
      origin = eye;
      dir = (px * half_w * r + py * half_h * u - w).normalized();
    } else {
      origin = eye + px * half_w * r + py * half_h * u;
      dir = -w;
    }
    RTCRayHit rh;
    rh.ray = make_ray(origin, dir, 0.0f, std::numeric_limits<float>::infinity());
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.u = rh.hit.v = 0.0f;
    rh.hit.Ng_x = rh.hit.Ng_y = rh.hit.Ng_z = 0.0f;
    rtcIntersect1(scene, &primary, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) {
      const float t = 0.5f * (1.0f - py);
      return (1.0f - t) * bg_top + t * bg_bottom;
    }
    const std::size_t g = rh.hit.geomID;
    const SceneMesh& m = meshes[g];
    const PreparedMesh& p = prepared[g];
    const Eigen::Index f = rh.hit.primID;
    const float bu = rh.hit.u, bv = rh.hit.v, bw = 1.0f - bu - bv;
    const int i0 = m.F(f, 0), i1 = m.F(f, 1), i2 = m.F(f, 2);
    auto normal_of = [&](int vi) {
      return Eigen::Vector3f(p.N[static_cast<std::size_t>(3 * vi)], p.N[static_cast<std::size_t>(3 * vi + 1)],
                             p.N[static_cast<std::size_t>(3 * vi + 2)]);
    };
    Eigen::Vector3f ns = bw * normal_of(i0) + bu * normal_of(i1) + bv * normal_of(i2);
    const Eigen::Vector3f ng(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
    if (ns.squaredNorm() == 0) ns = ng;
    ns.normalize();
    // Seen from behind (inside an open garment): flip to face the viewer.
    float side = 1.0f;
    if (ng.dot(dir) > 0) {
      ns = -ns;
      side = static_cast<float>(o.back_face_factor);
    }
    if (ns.dot(dir) > 0) ns -= 2.0f * ns.dot(dir) * dir;  // interpolated normal turned away: mirror it back
    const float ao = bw * vertex_ao(g, i0, occlusion) + bu * vertex_ao(g, i1, occlusion) + bv * vertex_ao(g, i2, occlusion);
    const Eigen::Vector3f albedo =
        p.face_albedo.empty() ? p.albedo
                              : Eigen::Vector3f(p.face_albedo[static_cast<std::size_t>(3 * f)],
                                                p.face_albedo[static_cast<std::size_t>(3 * f + 1)],
                                                p.face_albedo[static_cast<std::size_t>(3 * f + 2)]);
    const float light = static_cast<float>(o.ambient) * ao +
                        static_cast<float>(o.key_light) * std::max(0.0f, ns.dot(key)) * (0.5f + 0.5f * ao) +
                        static_cast<float>(o.fill_light) * std::max(0.0f, ns.dot(fill)) * (0.5f + 0.5f * ao);
    return side * light * albedo;
  };
  auto to_plane = [&](float x, float y) {
    return Eigen::Vector2f(2.0f * x / static_cast<float>(o.width) - 1.0f, 1.0f - 2.0f * y / static_cast<float>(o.height));
  };

  // Pass 1: one ray through each pixel centre.
  const std::size_t num_pixels = static_cast<std::size_t>(o.width) * static_cast<std::size_t>(o.height);
  std::vector<Eigen::Vector3f> colour(num_pixels);
  tbb::parallel_for(tbb::blocked_range<int>(0, o.height), [&](const tbb::blocked_range<int>& rows) {
    RTCIntersectContext primary, occlusion;
    rtcInitIntersectContext(&primary);
    rtcInitIntersectContext(&occlusion);
    primary.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    for (int y = rows.begin(); y != rows.end(); ++y)
      for (int x = 0; x < o.width; ++x) {
        const Eigen::Vector2f q = to_plane(static_cast<float>(x) + 0.5f, static_cast<float>(y) + 0.5f);
        colour[static_cast<std::size_t>(y) * static_cast<std::size_t>(o.width) + static_cast<std::size_t>(x)] =
            shade(q.x(), q.y(), primary, occlusion);
      }
  });

  // Pass 2 (adaptive anti-aliasing): pixels whose colour differs from a
  // neighbour's (silhouettes, occlusion and colour edges) are re-sampled with
  // n x n rays at sub-cell centres; pass 1's colours decide, so the set of
  // pixels is fixed before any is changed.
  const int n = o.supersampling;
  Image image(o.width, o.height);
  tbb::parallel_for(tbb::blocked_range<int>(0, o.height), [&](const tbb::blocked_range<int>& rows) {
    RTCIntersectContext primary, occlusion;
    rtcInitIntersectContext(&primary);
    rtcInitIntersectContext(&occlusion);
    primary.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    for (int y = rows.begin(); y != rows.end(); ++y)
      for (int x = 0; x < o.width; ++x) {
        const std::size_t at = static_cast<std::size_t>(y) * static_cast<std::size_t>(o.width) + static_cast<std::size_t>(x);
        Eigen::Vector3f c = colour[at];
        bool is_edge = false;
        for (int dy = -1; dy <= 1 && n > 1 && !is_edge; ++dy)
          for (int dx = -1; dx <= 1 && !is_edge; ++dx) {
            const int xx = x + dx, yy = y + dy;
            if ((dx == 0 && dy == 0) || xx < 0 || yy < 0 || xx >= o.width || yy >= o.height) continue;
            const Eigen::Vector3f& c2 = colour[static_cast<std::size_t>(yy) * static_cast<std::size_t>(o.width) + static_cast<std::size_t>(xx)];
            is_edge = (c - c2).cwiseAbs().maxCoeff() > kEdgeThreshold;
          }
        if (is_edge) {
          Eigen::Vector3f sum = Eigen::Vector3f::Zero();
          for (int sy = 0; sy < n; ++sy)
            for (int sx = 0; sx < n; ++sx) {
              const Eigen::Vector2f q = to_plane(static_cast<float>(x) + (static_cast<float>(sx) + 0.5f) / static_cast<float>(n),
                                                 static_cast<float>(y) + (static_cast<float>(sy) + 0.5f) / static_cast<float>(n));
              sum += shade(q.x(), q.y(), primary, occlusion);
            }
          c = sum / static_cast<float>(n * n);
        }
        std::uint8_t* px = image.pixel(x, y);
        px[0] = impl_->encode(c.x());
        px[1] = impl_->encode(c.y());
        px[2] = impl_->encode(c.z());
      }
  });
  // Embree keeps errors per thread: this reads the calling thread's, which
  // traced rows too (ray queries on a committed scene report none).
  throw_if_embree_failed(impl_->device, "Embree rays");
  return image;
}

Image render_image(const std::vector<SceneMesh>& meshes, const Camera& camera, const RenderOptions& options) {
  return Renderer(options).render(meshes, camera);
}

}  // namespace tryon::render
