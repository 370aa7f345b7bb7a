#include "tryon/core/embree_scene.h"

#include "tryon/core/embree_device.h"
#include "tryon/core/errors.h"
#include "tryon/core/geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace tryon {

struct EmbreeScene::Impl {
  MatrixX3dR V;  // double copies for exact-as-double distances
  MatrixX3iR F;
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  RTCGeometry geometry = nullptr;  // the scene's one triangle mesh (geometry id 0)
  float* vertex_buffer = nullptr;  // Embree-owned, with its tail padding

  ~Impl() {
    if (scene) rtcReleaseScene(scene);
  }
};

RTCDevice shared_embree_device() {
  // Function-local static: created once, thread-safely (C++11), released at exit.
  struct Device {
    RTCDevice handle = rtcNewDevice(nullptr);
    ~Device() {
      if (handle) rtcReleaseDevice(handle);
    }
  };
  static const Device device;
  if (!device.handle)
    throw SolverError("Embree: cannot create device (error " +
                      std::to_string(static_cast<int>(rtcGetDeviceError(nullptr))) + ")");
  return device.handle;
}

void throw_if_embree_failed(RTCDevice device, const char* step) {
  const RTCError code = rtcGetDeviceError(device);
  if (code != RTC_ERROR_NONE)
    throw SolverError(std::string(step) + ": Embree error " + std::to_string(static_cast<int>(code)));
}

namespace {

RTCRayHit make_ray(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_near, double t_far) {
  RTCRayHit rh;
  rh.ray.org_x = static_cast<float>(o.x());
  rh.ray.org_y = static_cast<float>(o.y());
  rh.ray.org_z = static_cast<float>(o.z());
  rh.ray.dir_x = static_cast<float>(d.x());
  rh.ray.dir_y = static_cast<float>(d.y());
  rh.ray.dir_z = static_cast<float>(d.z());
  rh.ray.tnear = static_cast<float>(t_near);
  rh.ray.tfar = static_cast<float>(std::min(t_far, static_cast<double>(std::numeric_limits<float>::max())));
  rh.ray.time = 0.0f;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rh.hit.u = rh.hit.v = 0.0f;
  rh.hit.Ng_x = rh.hit.Ng_y = rh.hit.Ng_z = 0.0f;
  return rh;
}

struct ClosestQuery {
  const MatrixX3dR* V;
  const MatrixX3iR* F;
  Eigen::Vector3d p;
  float slack;  // error of the float query position, added to every radius
  ClosestSurfacePoint best;
};

bool closest_point_callback(RTCPointQueryFunctionArguments* args) {
  auto* q = static_cast<ClosestQuery*>(args->userPtr);
  const int f = static_cast<int>(args->primID);
  if (q->best.is_found && f == q->best.face) return false;  // the hint, already measured
  const MatrixX3dR& V = *q->V;
  const MatrixX3iR& F = *q->F;
  const Eigen::Vector3d a = V.row(F(f, 0)).transpose(), b = V.row(F(f, 1)).transpose(),
                        c3 = V.row(F(f, 2)).transpose();
  // Embree culls whole leaves (several faces): a face whose own box is
  // farther than the best distance so far cannot be nearer, nor tie (the
  // box distance is a lower bound; the margin covers its rounding), so it
  // is skipped without the full point-triangle distance. The answer is the
  // one without the skip.
  if (q->best.is_found) {
    const Eigen::Array3d lo = a.array().min(b.array()).min(c3.array()), hi = a.array().max(b.array()).max(c3.array());
    const double box_d2 = (lo - q->p.array()).max(q->p.array() - hi).max(0.0).square().sum();
    if (box_d2 > q->best.distance * q->best.distance * (1 + 1e-9)) return false;
  }
  const ClosestPointOnTriangle c = closest_point_on_triangle(q->p, a, b, c3);
  const double d = std::sqrt(c.squared_distance);
  if (!q->best.is_found || d < q->best.distance || (d == q->best.distance && f < q->best.face)) {
    q->best = {true, f, c.point, d};
    // Shrink the search radius, rounded up so float culling never drops a tie.
    args->query->radius = static_cast<float>(d) * (1.0f + 1e-6f) + q->slack;
    return true;
  }
  return false;
}

// Context extended with the list the filter appends to: no global state.
struct CollectContext {
  RTCIntersectContext base;
  std::vector<RayHit>* hits;
};

void collect_filter(const RTCFilterFunctionNArguments* args) {
  // Single rays only (rtcIntersect1): N == 1.
  auto* ctx = reinterpret_cast<CollectContext*>(args->context);
  const RTCRay* ray = reinterpret_cast<const RTCRay*>(args->ray);
  const RTCHit* hit = reinterpret_cast<const RTCHit*>(args->hit);
  RayHit h;
  h.is_hit = true;
  h.t = ray->tfar;  // the candidate's distance is in tfar during the filter call
  h.face = static_cast<int>(hit->primID);
  h.u = hit->u;
  h.v = hit->v;
  ctx->hits->push_back(h);
  args->valid[0] = 0;  // reject, so traversal goes on to the next hit
}

}  // namespace

namespace {

void copy_to_float(const MatrixX3dR& V, float* out) {
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    for (int k = 0; k < 3; ++k) out[3 * i + k] = static_cast<float>(V(i, k));
}

}  // namespace

EmbreeScene::EmbreeScene(const TriangleMesh& mesh, Updates updates) : impl_(std::make_unique<Impl>()) {
  num_faces_ = mesh.num_faces();
  impl_->V = mesh.V;
  impl_->F = mesh.F;
  impl_->device = shared_embree_device();
  rtcGetDeviceError(impl_->device);  // start from a clear error state on this thread

  impl_->scene = rtcNewScene(impl_->device);
  const bool refitted = updates == Updates::Refit;
  rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION |
                                     (refitted ? RTC_SCENE_FLAG_DYNAMIC : RTC_SCENE_FLAG_NONE));
  rtcSetSceneBuildQuality(impl_->scene, refitted ? RTC_BUILD_QUALITY_LOW : RTC_BUILD_QUALITY_MEDIUM);

  RTCGeometry geom = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  // A refitted geometry keeps its hierarchy and moves its boxes when the
  // vertices change (Embree's RTC_BUILD_QUALITY_REFIT).
  if (refitted) rtcSetGeometryBuildQuality(geom, RTC_BUILD_QUALITY_REFIT);
  // Buffers owned by Embree (rtcSetNewGeometryBuffer) come with the tail
  // padding its 16-byte vertex loads need; shared buffers would have to add it.
  float* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0,
                                                          RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                          static_cast<size_t>(mesh.num_vertices())));
  unsigned* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0,
                                                                RTC_FORMAT_UINT3, 3 * sizeof(unsigned),
                                                                static_cast<size_t>(mesh.num_faces())));
  if (!vb || !ib) {
    rtcReleaseGeometry(geom);
    throw_if_embree_failed(impl_->device, "Embree buffer allocation");
    throw SolverError("Embree: buffer allocation failed");
  }
  copy_to_float(mesh.V, vb);
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) ib[3 * f + k] = static_cast<unsigned>(mesh.F(f, k));
  rtcCommitGeometry(geom);
  rtcAttachGeometryByID(impl_->scene, geom, 0);
  rtcReleaseGeometry(geom);  // the scene holds its own reference
  impl_->geometry = geom;
  impl_->vertex_buffer = vb;
  rtcCommitScene(impl_->scene);
  throw_if_embree_failed(impl_->device, "Embree scene build");
}

void EmbreeScene::update_vertices(const MatrixX3dR& V) {
  if (V.rows() != impl_->V.rows())
    throw InvalidInput("Embree scene: " + std::to_string(V.rows()) + " vertices given, " +
                       std::to_string(impl_->V.rows()) + " expected (the same mesh)");
  impl_->V = V;
  copy_to_float(V, impl_->vertex_buffer);
  rtcUpdateGeometryBuffer(impl_->geometry, RTC_BUFFER_TYPE_VERTEX, 0);
  rtcCommitGeometry(impl_->geometry);
  rtcCommitScene(impl_->scene);
  throw_if_embree_failed(impl_->device, "Embree scene update");
}

const MatrixX3dR& EmbreeScene::vertices() const { return impl_->V; }
const MatrixX3iR& EmbreeScene::faces() const { return impl_->F; }

bool keep_scene_current(std::unique_ptr<EmbreeScene>& scene, const TriangleMesh& mesh) {
  if (!scene || scene->faces() != mesh.F) {
    scene = std::make_unique<EmbreeScene>(mesh, EmbreeScene::Updates::Refit);
    return true;
  }
  if (scene->vertices() == mesh.V) return false;
  scene->update_vertices(mesh.V);
  return true;
}

EmbreeScene::~EmbreeScene() = default;

RayHit EmbreeScene::first_hit(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                              double t_near, double t_far) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh = make_ray(origin, direction, t_near, t_far);
  rtcIntersect1(impl_->scene, &context, &rh);
  RayHit out;
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return out;
  out.is_hit = true;
  out.t = rh.ray.tfar;
  out.face = static_cast<int>(rh.hit.primID);
  out.u = rh.hit.u;
  out.v = rh.hit.v;
  return out;
}

ClosestSurfacePoint EmbreeScene::closest_point(const Eigen::Vector3d& p, double max_distance) const {
  return closest_point_from(p, {}, max_distance);
}

ClosestSurfacePoint EmbreeScene::closest_point_near(const Eigen::Vector3d& p, int face_hint) const {
  if (face_hint < 0 || face_hint >= num_faces_) return closest_point(p);
  const auto& V = impl_->V;
  const auto& F = impl_->F;
  const ClosestPointOnTriangle c = closest_point_on_triangle(p, V.row(F(face_hint, 0)).transpose(),
                                                            V.row(F(face_hint, 1)).transpose(),
                                                            V.row(F(face_hint, 2)).transpose());
  const double d = std::sqrt(c.squared_distance);
  if (!std::isfinite(d)) return closest_point(p);
  return closest_point_from(p, {true, face_hint, c.point, d}, d);
}

ClosestSurfacePoint EmbreeScene::closest_point_from(const Eigen::Vector3d& p, const ClosestSurfacePoint& start,
                                                    double max_distance) const {
  RTCPointQuery query;
  query.x = static_cast<float>(p.x());
  query.y = static_cast<float>(p.y());
  query.z = static_cast<float>(p.z());
  query.time = 0.0f;
  // The float query point is off by up to half an ulp of its largest
  // coordinate: widen the radius by that so the true closest face is never
  // culled. Relative only (the smallest normal float guards the origin): an
  // absolute metre here made every face a candidate on a body of 1e-8 m.
  const float slack = 4.0f * std::numeric_limits<float>::epsilon() * static_cast<float>(p.cwiseAbs().maxCoeff()) +
                      4.0f * std::numeric_limits<float>::min();
  query.radius = static_cast<float>(std::min(max_distance, 1e30)) * (1.0f + 1e-6f) + slack;
  RTCPointQueryContext context;
  rtcInitPointQueryContext(&context);
  ClosestQuery q{&impl_->V, &impl_->F, p, slack, start};
  rtcPointQuery(impl_->scene, &query, &context, &closest_point_callback, &q);
  if (q.best.is_found && q.best.distance > max_distance) return {};
  return q.best;
}

std::vector<RayHit> EmbreeScene::all_hits(const Eigen::Vector3d& origin,
                                          const Eigen::Vector3d& direction, double t_near,
                                          double merge_tolerance) const {
  std::vector<RayHit> hits;
  CollectContext ctx;
  rtcInitIntersectContext(&ctx.base);
  ctx.base.filter = &collect_filter;
  ctx.hits = &hits;
  RTCRayHit rh = make_ray(origin, direction, t_near, 1e30);
  rtcIntersect1(impl_->scene, &ctx.base, &rh);
  std::sort(hits.begin(), hits.end(), [](const RayHit& a, const RayHit& b) {
    return a.t != b.t ? a.t < b.t : a.face < b.face;
  });
  std::vector<RayHit> merged;
  merged.reserve(hits.size());
  for (const RayHit& h : hits)
    if (merged.empty() || h.t - merged.back().t > merge_tolerance) merged.push_back(h);
  return merged;
}

}  // namespace tryon
