#include "tryon/rig/bone_heat.h"

#include "tryon/core/embree_scene.h"
#include "tryon/core/errors.h"
#include "tryon/validate/mesh_report.h"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <bitset>
#include <chrono>
#include <memory>
#include <sstream>
#include <cmath>
#include <ctime>

namespace tryon::rig {

namespace {

using Clock = std::chrono::steady_clock;

// Wall and process CPU time since construction.
class StageTimer {
 public:
  StageTimer() : wall_(Clock::now()), cpu_(std::clock()) {}
  BoneHeatReport::StageTime elapsed() const {
    return {std::chrono::duration<double, std::milli>(Clock::now() - wall_).count(),
            1000.0 * static_cast<double>(std::clock() - cpu_) / CLOCKS_PER_SEC};
  }

 private:
  Clock::time_point wall_;
  std::clock_t cpu_;
};

constexpr int kMaxBones = 64;  // bones per vertex are a 64-bit mask

void check_options(const BoneHeatOptions& o) {
  if (!(o.heat > 0) || !std::isfinite(o.heat))
    throw InvalidInput("bone heat: heat constant c must be > 0, got " + std::to_string(o.heat));
  if (!(o.min_weight >= 0 && o.min_weight < 0.5))
    throw InvalidInput("bone heat: min_weight must be in [0, 0.5), got " + std::to_string(o.min_weight));
  if (o.max_influences < 1 || o.max_influences > 8)
    throw InvalidInput("bone heat: max_influences must be in [1, 8], got " + std::to_string(o.max_influences));
  if (!(o.tie_tolerance >= 0))
    throw InvalidInput("bone heat: tie_tolerance must be >= 0, got " + std::to_string(o.tie_tolerance));
  if (!(o.leaf_bone_fraction > 0))
    throw InvalidInput("bone heat: leaf_bone_fraction must be > 0, got " + std::to_string(o.leaf_bone_fraction));
  if (o.max_visibility_tests < 1)
    throw InvalidInput("bone heat: max_visibility_tests must be >= 1, got " + std::to_string(o.max_visibility_tests));
  if (!(o.visibility_epsilon >= 0 && o.visibility_epsilon < 0.5))
    throw InvalidInput("bone heat: visibility_epsilon must be in [0, 0.5), got " +
                       std::to_string(o.visibility_epsilon));
}

// Returns whether the faces point inward.
bool check_body(const TriangleMesh& body) {
  check_mesh(body, "body");
  if (body.is_empty()) throw InvalidInput("body: empty mesh");
  validate::MeshAnalysisOptions ao;
  ao.check_self_intersections = false;
  const validate::MeshReport r = validate::analyse_mesh(body, ao);
  const std::string hint = " (try `tryon info --repair`)";
  if (r.num_unreferenced_vertices > 0)
    throw TopologyError("body: " + std::to_string(r.num_unreferenced_vertices) +
                        " vertices are used by no face; bone heat needs every vertex on the surface" + hint);
  if (!r.boundary_loops.empty())
    throw TopologyError("body: not closed: " + std::to_string(r.boundary_loops.size()) +
                        " boundary loop(s), the first through vertex " + std::to_string(r.boundary_loops[0][0]) + hint);
  if (!r.non_manifold_edges.empty())
    throw TopologyError("body: " + std::to_string(r.non_manifold_edges.size()) + " non-manifold edge(s), the first (" +
                        std::to_string(r.non_manifold_edges[0][0]) + ", " + std::to_string(r.non_manifold_edges[0][1]) +
                        ")" + hint);
  if (!r.non_manifold_vertices.empty())
    throw TopologyError("body: " + std::to_string(r.non_manifold_vertices.size()) +
                        " non-manifold vertex(es), the first " + std::to_string(r.non_manifold_vertices[0]) + hint);
  if (r.components.size() != 1)
    throw TopologyError("body: " + std::to_string(r.components.size()) +
                        " connected components; bone heat needs one closed surface" + hint);
  if (!r.is_oriented())
    throw TopologyError("body: faces not consistently oriented (" + std::to_string(r.inconsistent_edges.size()) +
                        " inconsistent edges)" + hint);
  // An inward-oriented body is accepted: areas, cotangents and rays do not
  // depend on the orientation, so its weights are those of the outward body.
  return !r.components[0].is_outward;  // closed and oriented: the sign of its volume, at any scale
}

// Joints (and leaf bone ends) farther outside the body's box than the box's
// own size are a wrong skeleton or wrong units, not a pose: refused before
// any ray is cast (Embree aborts on rays with huge origins).
void check_skeleton_near_body(const motion::Skeleton& s, const TriangleMesh& body) {
  const Eigen::AlignedBox3d box = bounding_box(body);
  const double size = box.diagonal().norm();
  auto check = [&](const Eigen::Vector3d& p, const std::string& what) {
    if (box.exteriorDistance(p) > size) {
      std::ostringstream msg;
      msg << "skeleton '" << s.name << "': " << what << " (" << p.x() << ", " << p.y() << ", " << p.z()
          << ") lies " << box.exteriorDistance(p) << " m outside the body's bounding box, more than the box's size ("
          << size << " m): is the skeleton for this body, in the same units?";
      throw InvalidInput(msg.str());
    }
  };
  for (const auto& joint : s.joints) {
    check(joint.position, "joint '" + joint.name + "'");
    if (joint.end) check(*joint.end, "the end of joint '" + joint.name + "'");
  }
}

void check_skeleton(const motion::Skeleton& s) {
  if (!s.has_positions) throw InvalidInput("skeleton '" + s.name + "' has no joint positions");
  const motion::Skeleton& ref = motion::human_skeleton();
  if (s.num_joints() != ref.num_joints())
    throw InvalidInput("skeleton '" + s.name + "' has " + std::to_string(s.num_joints()) +
                       " joints; the built-in skeleton has " + std::to_string(ref.num_joints()));
  for (int j = 0; j < s.num_joints(); ++j) {
    const auto& a = s.joints[j];
    const auto& b = ref.joints[j];
    if (a.name != b.name || a.parent != b.parent)
      throw InvalidInput("skeleton '" + s.name + "': joint " + std::to_string(j) + " is '" + a.name +
                         "' with parent " + std::to_string(a.parent) + "; the built-in skeleton has '" + b.name +
                         "' with parent " + std::to_string(b.parent));
    if (!a.position.allFinite())
      throw InvalidInput("skeleton '" + s.name + "': joint '" + a.name + "' has a non-finite position");
  }
}

// Closest point of segment [a, b] to p.
Eigen::Vector3d closest_on_segment(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return a + t * ab;
}

}  // namespace

std::vector<Bone> skeleton_bones(const motion::Skeleton& skeleton, double leaf_bone_fraction) {
  if (!skeleton.has_positions) throw InvalidInput("skeleton '" + skeleton.name + "' has no joint positions");
  std::vector<Bone> bones;
  for (int j = 0; j < skeleton.num_joints(); ++j) {
    const auto& joint = skeleton.joints[j];
    const std::vector<int> children = skeleton.children(j);
    for (int c : children) bones.push_back({j, c, joint.position, skeleton.joints[c].position});
    if (children.empty()) {
      Eigen::Vector3d end;
      if (joint.end) {
        end = *joint.end;
      } else if (joint.parent >= 0) {
        end = joint.position + leaf_bone_fraction * (joint.position - skeleton.joints[joint.parent].position);
      } else {
        end = joint.position;  // a lone root: a point bone
      }
      bones.push_back({j, -1, joint.position, end});
    }
  }
  return bones;
}

SkinWeights bone_heat_weights(const TriangleMesh& body, const motion::Skeleton& skeleton,
                              const BoneHeatOptions& options, BoneHeatReport* report_out) {
  const StageTimer t_start;
  BoneHeatReport report;
  check_options(options);
  report.is_inward = check_body(body);
  check_skeleton(skeleton);
  check_skeleton_near_body(skeleton, body);
  const std::vector<Bone> bones = skeleton_bones(skeleton, options.leaf_bone_fraction);
  TRYON_ASSERT(static_cast<int>(bones.size()) <= kMaxBones, "too many bones for the per-vertex bone mask");
  report.num_bones = static_cast<int>(bones.size());
  report.check = t_start.elapsed();

  const int nv = body.num_vertices(), nf = body.num_faces(), nj = skeleton.num_joints();
  const int nb = static_cast<int>(bones.size());
  const Eigen::AlignedBox3d box = bounding_box(body);
  const double scale = box.diagonal().norm();

  // Cotangent stiffness K = -M L and lumped mass M (area / 3 per corner).
  auto t0 = std::make_unique<StageTimer>();
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(static_cast<std::size_t>(nf) * 6 + nv);
  Eigen::VectorXd mass = Eigen::VectorXd::Zero(nv);
  Eigen::VectorXd diagonal = Eigen::VectorXd::Zero(nv);  // K_ii, added with M H below
  for (int f = 0; f < nf; ++f) {
    const int idx[3] = {body.F(f, 0), body.F(f, 1), body.F(f, 2)};
    const Eigen::Vector3d x[3] = {body.V.row(idx[0]).transpose(), body.V.row(idx[1]).transpose(),
                                  body.V.row(idx[2]).transpose()};
    const double double_area = (x[1] - x[0]).cross(x[2] - x[0]).norm();
    for (int c = 0; c < 3; ++c) mass[idx[c]] += double_area / 6.0;
    if (!(double_area > 1e-14 * scale * scale)) continue;  // a sliver adds no stiffness (its cotangents blow up)
    for (int c = 0; c < 3; ++c) {
      // cot of the angle at corner c, opposite the edge (c+1, c+2).
      const int i = idx[(c + 1) % 3], k = idx[(c + 2) % 3];
      const Eigen::Vector3d e1 = x[(c + 1) % 3] - x[c], e2 = x[(c + 2) % 3] - x[c];
      const double w = 0.5 * e1.dot(e2) / double_area;
      triplets.emplace_back(i, k, -w);
      triplets.emplace_back(k, i, -w);
      diagonal[i] += w;
      diagonal[k] += w;
    }
  }
  report.laplacian = t0->elapsed();

  // Nearest visible bone per vertex: H_ii and the set of nearest bones (a mask).
  t0 = std::make_unique<StageTimer>();
  const EmbreeScene scene(body);
  // Joints outside the body mean a skeleton of other units, pose or place:
  // inside by ray parity, the majority of three axis rays (Embree hits are
  // candidates; a vote keeps a ray through an edge from deciding alone).
  for (int j = 0; j < nj; ++j) {
    int votes = 0;
    for (int a = 0; a < 3; ++a) {
      Eigen::Vector3d dir = Eigen::Vector3d::Zero();
      dir[a] = 1;
      votes += scene.all_hits(skeleton.joints[j].position, dir).size() % 2 == 1;
    }
    if (votes < 2) report.joints_outside.push_back(skeleton.joints[j].name);
  }
  if (2 * static_cast<int>(report.joints_outside.size()) > nj)
    throw InvalidInput("skeleton '" + skeleton.name + "': " + std::to_string(report.joints_outside.size()) + " of " +
                       std::to_string(nj) + " joints (" + report.joints_outside.front() +
                       ", ...) are outside the body; the skeleton is not inside the body (units? pose?)");
  const double d_floor = 1e-6 * scale;
  Eigen::VectorXd heat = Eigen::VectorXd::Zero(nv);
  std::vector<std::uint64_t> nearest_mask(nv, 0);
  std::vector<int> nearest_any(nv, -1);  // nearest bone by distance, visible or not
  std::vector<int> rays(nv, 0);
  tbb::parallel_for(tbb::blocked_range<int>(0, nv, 256), [&](const tbb::blocked_range<int>& range) {
    std::array<double, kMaxBones> dist;
    std::array<Eigen::Vector3d, kMaxBones> closest;
    std::array<int, kMaxBones> order;
    for (int v = range.begin(); v != range.end(); ++v) {
      const Eigen::Vector3d p = body.V.row(v).transpose();
      for (int b = 0; b < nb; ++b) {
        closest[b] = closest_on_segment(p, bones[b].a, bones[b].b);
        dist[b] = (p - closest[b]).norm();
        order[b] = b;
      }
      std::stable_sort(order.begin(), order.begin() + nb, [&](int a, int b) { return dist[a] < dist[b]; });
      nearest_any[v] = order[0];
      auto visible = [&](int b) {
        const double d = dist[b];
        if (d <= d_floor) return true;
        ++rays[v];
        const Eigen::Vector3d dir = (p - closest[b]) / d;
        return !scene.first_hit(closest[b], dir, 0.0, d * (1.0 - options.visibility_epsilon)).is_hit;
      };
      double d_best = -1;
      std::uint64_t mask = 0;
      for (int r = 0; r < nb; ++r) {
        if (d_best < 0 && r >= options.max_visibility_tests) break;
        const int b = order[r];
        if (d_best >= 0 && dist[b] > d_best * (1.0 + options.tie_tolerance) + d_floor) break;
        if (!visible(b)) continue;
        if (d_best < 0) d_best = dist[b];
        mask |= std::uint64_t{1} << b;
      }
      nearest_mask[v] = mask;
      if (mask != 0) {
        const double d = std::max(d_best, d_floor);
        heat[v] = options.heat / (d * d);  // paper, eq. 1: H_jj = c / d(j)^2
      }
    }
  });
  for (int v = 0; v < nv; ++v) {
    report.num_rays += rays[v];
    report.num_invisible += nearest_mask[v] == 0;
  }
  if (report.num_invisible == nv)
    throw InvalidInput("skeleton '" + skeleton.name +
                       "': no body vertex sees any bone; the skeleton is not inside the body (units? pose?)");
  report.visibility = t0->elapsed();

  // A = K + M H, factorised once.
  t0 = std::make_unique<StageTimer>();
  for (int v = 0; v < nv; ++v) triplets.emplace_back(v, v, diagonal[v] + mass[v] * heat[v]);
  Eigen::SparseMatrix<double> A(nv, nv);
  A.setFromTriplets(triplets.begin(), triplets.end());
  std::vector<Eigen::Triplet<double>>().swap(triplets);
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::AMDOrdering<int>> ldlt;
  ldlt.compute(A);
  if (ldlt.info() != Eigen::Success)
    throw SolverError("bone heat: the sparse Cholesky factorisation of K + M H failed (degenerate body faces?)");
  report.factor_nonzeros = ldlt.matrixL().nestedExpression().nonZeros();
  report.factor = t0->elapsed();

  // One solve per joint, each into its own column: (K + M H) w_j = M H p_j.
  t0 = std::make_unique<StageTimer>();
  std::vector<std::uint64_t> joint_bones(nj, 0);
  for (int b = 0; b < nb; ++b) joint_bones[bones[b].joint] |= std::uint64_t{1} << b;
  Eigen::MatrixXd W(nv, nj);
  tbb::parallel_for(0, nj, [&](int j) {
    Eigen::VectorXd rhs(nv);
    for (int v = 0; v < nv; ++v) {
      const std::uint64_t m = nearest_mask[v];
      if (m == 0) {
        rhs[v] = 0;
        continue;
      }
      const double share =
          static_cast<double>(std::bitset<64>(m & joint_bones[j]).count()) / static_cast<double>(std::bitset<64>(m).count());
      rhs[v] = mass[v] * heat[v] * share;
    }
    W.col(j) = ldlt.solve(rhs);
  });
  report.solve = t0->elapsed();

  // Clamp, keep the k largest, normalise.
  t0 = std::make_unique<StageTimer>();
  const int k = options.max_influences;
  SkinWeights out;
  out.joint = MatrixXiR::Constant(nv, k, -1);
  out.weight = MatrixXdR::Zero(nv, k);
  for (const auto& joint : skeleton.joints) out.joint_names.push_back(joint.name);
  out.body = body_fingerprint(body);
  std::vector<char> took_nearest(nv, 0);
  tbb::parallel_for(tbb::blocked_range<int>(0, nv, 1024), [&](const tbb::blocked_range<int>& range) {
    std::vector<std::pair<double, int>> cand;
    cand.reserve(nj);
    for (int v = range.begin(); v != range.end(); ++v) {
      cand.clear();
      for (int j = 0; j < nj; ++j)
        if (W(v, j) > 0) cand.emplace_back(W(v, j), j);
      std::sort(cand.begin(), cand.end(), [](const auto& a, const auto& b) {
        return a.first != b.first ? a.first > b.first : a.second < b.second;
      });
      // Continuous truncation: subtract t = max(min_weight, w_(k+1)) from the k
      // largest, so a joint's weight fades to 0 where it leaves the top k or
      // drops below min_weight, instead of jumping by w_(k+1) between
      // neighbours that keep different joints (such seams flip triangles).
      const double t = std::max(options.min_weight, static_cast<int>(cand.size()) > k ? cand[k].first : 0.0);
      int kept = 0;
      double sum = 0;
      for (int s = 0; s < std::min(k, static_cast<int>(cand.size())); ++s)
        if (cand[s].first - t > 0) {
          cand[kept] = {cand[s].first - t, cand[s].second};
          sum += cand[kept++].first;
        }
      if (kept == 0) {
        // Only where the k+1 largest tie: plain truncation.
        for (int s = 0; s < std::min(k, static_cast<int>(cand.size())); ++s)
          if (cand[s].first >= options.min_weight) {
            cand[kept] = cand[s];
            sum += cand[kept++].first;
          }
      }
      cand.resize(kept);
      if (cand.empty() || !(sum > 0) || !std::isfinite(sum)) {
        took_nearest[v] = 1;
        out.joint(v, 0) = bones[nearest_any[v]].joint;
        out.weight(v, 0) = 1.0;
        continue;
      }
      for (int s = 0; s < static_cast<int>(cand.size()); ++s) {
        out.joint(v, s) = cand[s].second;
        out.weight(v, s) = cand[s].first / sum;
      }
    }
  });
  for (int v = 0; v < nv; ++v) {
    report.num_nearest_fallback += took_nearest[v];
    if (took_nearest[v] || nearest_mask[v] == 0) out.fallback_vertices.push_back(v);
  }
  report.select = t0->elapsed();
  report.total = t_start.elapsed();
  if (report_out) *report_out = report;
  return out;
}

}  // namespace tryon::rig
