#pragma once
// What the body contact and the garment response share: a displacement
// field on a mesh's vertices, grown into a smooth falloff around the
// vertices that were pushed (umbrella smoothing with the pushed vertices
// held), and the smooth surface normal at a closest point.
#include "tryon/core/embree_scene.h"
#include "tryon/core/mesh.h"
#include "tryon/validate/intersections.h"

#include <Eigen/Core>

#include <vector>

namespace tryon::contact::internal {

using Vec3 = Eigen::Vector3d;

/// The vertices within `rings` edge rings of `seeds` (seeds excluded), sorted.
std::vector<int> ring_neighbourhood(const validate::SelfIntersectionTopology& topology, const std::vector<int>& seeds,
                                    int rings);

/// Jacobi steps of D_v <- (1 - lambda) D_v + lambda mean(D_neighbours) on the
/// `free` vertices only; every other vertex keeps its displacement (the
/// pushed ones hold theirs, the rest stay at zero), so the field falls off
/// smoothly from the pushes to nothing `rings` rings away. Deterministic
/// (each step reads the previous one).
void smooth_displacement(const validate::SelfIntersectionTopology& topology, const std::vector<int>& free, int steps,
                         double lambda, std::vector<Vec3>& D);

/// The smooth (vertex-normal interpolated) outward normal of `mesh` at a
/// point of face f, given the mesh's unit vertex normals N; the face normal
/// where they cancel.
Vec3 smooth_normal_at(const TriangleMesh& mesh, const MatrixX3dR& N, int face, const Vec3& point);

/// The first face of `mesh` along origin + t dir, t in (t_near, t_far], that
/// faces back against n (its normal n_f with n_f . n < 0: another part's
/// surface seen from this one) and does not use vertex `skip` (-1: none);
/// its t, or -1 when there is none.
double first_facing_hit(const EmbreeScene& scene, const TriangleMesh& mesh, int skip, const Vec3& origin,
                        const Vec3& dir, const Vec3& n, double t_near, double t_far);

/// The same, the first `count` such faces' t (fewer when there are fewer), increasing.
std::vector<double> facing_hits(const EmbreeScene& scene, const TriangleMesh& mesh, int skip, const Vec3& origin,
                                const Vec3& dir, const Vec3& n, double t_near, double t_far, int count);

}  // namespace tryon::contact::internal
