#include "refine_embedding.h"

#include "tryon/core/errors.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace tryon::rig::internal {

using Eigen::Vector3d;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A polyline with its cumulative arc length.
struct Polyline {
  std::vector<Vector3d> p;
  std::vector<double> s;
  void push(const Vector3d& q) {
    if (!p.empty() && (q - p.back()).norm() < 1e-12) return;
    s.push_back(p.empty() ? 0.0 : s.back() + (q - p.back()).norm());
    p.push_back(q);
  }
  double length() const { return s.empty() ? 0.0 : s.back(); }
  Vector3d at(double t) const {
    if (p.size() == 1 || t <= 0) return p.front();
    if (t >= length()) return p.back();
    const auto it = std::upper_bound(s.begin(), s.end(), t);
    const std::size_t i = static_cast<std::size_t>(it - s.begin());
    const double a = (t - s[i - 1]) / std::max(s[i] - s[i - 1], 1e-300);
    return p[i - 1] + a * (p[i] - p[i - 1]);
  }
  // Direction of increasing arc length, over a window of +-w.
  Vector3d tangent(double t, double w) const {
    const Vector3d d = at(std::min(t + w, length())) - at(std::max(t - w, 0.0));
    const double n = d.norm();
    return n > 0 ? Vector3d(d / n) : Vector3d(1, 0, 0);
  }
};

// Cross-sections of the body by rays from a point perpendicular to an axis.
class Sections {
 public:
  explicit Sections(const DistanceField& field) : field_(field), scene_(field.scene()) {}
  static constexpr int kRays = 16;

  double exit(const Vector3d& q, const Vector3d& dir) const {
    const RayHit h = scene_.first_hit(q, dir, 0.0);
    return h.is_hit ? h.t : kInf;
  }
  std::array<double, kRays> radii(const Vector3d& q, const Vector3d& t, std::array<Vector3d, kRays>* dirs = nullptr) const {
    Vector3d u = t.unitOrthogonal(), v = t.cross(u);
    std::array<double, kRays> r;
    for (int k = 0; k < kRays; ++k) {
      const double a = 2 * M_PI * k / kRays;
      const Vector3d d = std::cos(a) * u + std::sin(a) * v;
      if (dirs) (*dirs)[k] = d;
      r[k] = exit(q, d);
    }
    return r;
  }
  // The centre of the section through q perpendicular to t: each line through
  // q along a ray direction has its chord midpoint at the projection of the
  // centre offset; averaging over directions halves it (a few iterations).
  Vector3d centre(Vector3d q, const Vector3d& t, int iterations = 3) const {
    // A point outside (a chain point past a thin part) is first brought just
    // inside, past its closest surface point.
    Vector3d closest;
    const double d = field_.exact(q, &closest);
    if (d < 0) q = closest + (closest - q).normalized() * 1e-3;
    for (int it = 0; it < iterations; ++it) {
      std::array<Vector3d, kRays> dirs;
      const auto r = radii(q, t, &dirs);
      Vector3d offset = Vector3d::Zero();
      for (int k = 0; k < kRays / 2; ++k) {
        const double a = r[k], b = r[k + kRays / 2];
        if (!std::isfinite(a) || !std::isfinite(b)) return q;  // q is not inside a closed section
        offset += (a - b) * dirs[k];
      }
      q += offset * (2.0 / kRays);
    }
    return q;
  }
  // Largest chord through q perpendicular to t.
  double width(const Vector3d& q, const Vector3d& t) const {
    const auto r = radii(q, t);
    double w = 0;
    for (int k = 0; k < kRays / 2; ++k) w = std::max(w, r[k] + r[k + kRays / 2]);
    return w;
  }

 private:
  const DistanceField& field_;
  const EmbreeScene& scene_;
};

}  // namespace

motion::Skeleton refine_embedding(const TriangleMesh& body, const DistanceField& field, const MedialGraph& graph,
                                  const DiscreteEmbedding& discrete, double height, double floor_y) {
  const double H = height;
  const auto& rs = reduced_skeleton();
  auto index = [&](const std::string& name) {
    for (std::size_t j = 0; j < rs.size(); ++j)
      if (name == rs[j].name) return static_cast<int>(j);
    TRYON_ASSERT(false, "no reduced joint " + name);
  };
  auto node = [&](const std::string& name) { return Vector3d(graph.centre[discrete.node[index(name)]]); };
  auto chain = [&](const std::vector<std::string>& joints) {
    Polyline line;
    for (const auto& j : joints)
      for (const int n : discrete.path[index(j)]) line.push(graph.centre[n]);
    return line;
  };
  const Sections sections(field);
  const Vector3d up(0, 1, 0);

  motion::Skeleton s = motion::human_skeleton();
  auto set = [&](const std::string& name, const Vector3d& p) { s.joints[s.find(name)].position = p; };

  // The farthest surface point from `from` along `dir` among the vertices
  // within `reach` of it, on the line from `from` along `dir`: the tip of a
  // hand or a foot.
  auto tip = [&](const Vector3d& from, const Vector3d& dir, double reach) {
    double best = 0;
    for (int v = 0; v < body.num_vertices(); ++v) {
      const Vector3d p = body.V.row(v).transpose();
      if ((p - from).squaredNorm() > reach * reach) continue;
      best = std::max(best, (p - from).dot(dir));
    }
    return Vector3d(from + best * dir);
  };
  // Least-squares line through points: centroid and unit direction (sign of `hint`).
  auto fit_line = [](const std::vector<Vector3d>& pts, const Vector3d& hint) {
    Vector3d c = Vector3d::Zero();
    for (const auto& p : pts) c += p;
    c /= static_cast<double>(pts.size());
    Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
    for (const auto& p : pts) m += (p - c) * (p - c).transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(m);
    Vector3d d = es.eigenvectors().col(2);
    if (d.dot(hint) < 0) d = -d;
    return std::make_pair(c, d);
  };

  // Crotch: the lowest point of the torso between the legs: a vertical ray
  // up the legs' mid-line from below the feet; its first entry into the body
  // above 30% of the height.
  const Vector3d legs_mid = 0.5 * (node("l_knee") + node("r_knee"));
  double crotch_y = std::numeric_limits<double>::quiet_NaN();
  {
    const Vector3d from(legs_mid.x(), floor_y - 0.01 * H, legs_mid.z());
    for (const auto& h : field.scene().all_hits(from, up)) {
      const double y = from.y() + h.t;
      const Vector3d a = body.V.row(body.F(h.face, 0)).transpose(), b = body.V.row(body.F(h.face, 1)).transpose(),
                     c = body.V.row(body.F(h.face, 2)).transpose();
      const bool is_entry = (b - a).cross(c - a).dot(up) < 0;
      if (is_entry && y > floor_y + 0.3 * H) {
        crotch_y = y;
        break;
      }
    }
  }
  if (!std::isfinite(crotch_y) || crotch_y > floor_y + 0.65 * H)
    throw SolverError("skeleton embedding: found no crotch between the legs (legs together or not a standing human)");

  // Calibrated constants (fractions of the height), docs/rig.md "Refinement".
  constexpr double shoulder_offset = -0.009, shoulder_slope = 0.043, hip_offset = 0.066;
  Vector3d hip_mid = Vector3d::Zero(), shoulder_mid = Vector3d::Zero();
  for (const std::string side : {"l_", "r_"}) {
    // Arm: neck node -> shoulder -> elbow -> hand node, extended to the tip.
    Polyline arm = chain({side + "shoulder", side + "elbow", side + "hand"});
    {
      const Vector3d hand = arm.p.back();
      const Vector3d out = (hand - arm.at(arm.length() - 0.06 * H)).normalized();
      arm.push(tip(hand, out, 0.2 * H));
    }
    const double L = arm.length();
    // Wrist: the narrowest section 6% to 17% of the height from the tip.
    double best_w = kInf, wrist_u = 0.1 * H;
    Vector3d wrist = arm.at(L - wrist_u);
    for (double u = 0.06 * H; u <= 0.17 * H; u += 0.004 * H) {
      const Vector3d t = arm.tangent(L - u, 0.02 * H);
      const Vector3d c = sections.centre(arm.at(L - u), t);
      const double w = sections.width(c, t);
      if (w < best_w) best_w = w, wrist_u = u, wrist = c;
    }
    // The narrowest section lies a little above the joint (the hand's
    // flesh starts before the carpus): move 0.8% of the height toward the tip.
    wrist_u -= 0.008 * H;
    wrist = sections.centre(arm.at(L - wrist_u), arm.tangent(L - wrist_u, 0.02 * H));
    // Upper-arm axis: a line through the section centres 15% to 21% of the
    // height beyond the wrist (the upper arm of an adult); the arm root is the
    // first point along that line, going in, whose downward exit
    // (perpendicular to the axis, toward the floor) exceeds twice the median
    // exit over the fitted range: the armpit, where the torso begins.
    std::vector<Vector3d> upper;
    for (double u = wrist_u + 0.15 * H; u <= std::min(L, wrist_u + 0.21 * H); u += 0.005 * H) {
      const Vector3d t = arm.tangent(L - u, 0.02 * H);
      upper.push_back(sections.centre(arm.at(L - u), t));
    }
    if (upper.size() < 2)
      throw SolverError("skeleton embedding: the " + std::string(side == "l_" ? "left" : "right") +
                        " arm chain is too short for an upper arm (" + std::to_string(L) +
                        " m from the neck to the hand tip); the body may not be a human in a T- or A-pose");
    const auto [ac, ad] = fit_line(upper, upper.back() - upper.front());
    Vector3d down = -up - (-up).dot(ad) * ad;
    if (down.norm() < 1e-6) down = Vector3d(0, 0, -1);
    down.normalize();
    // Copies: a lambda may not capture a structured binding before C++20.
    auto down_exit = [&, ac = ac, ad = ad](double lambda) {
      const Vector3d q = sections.centre(ac + lambda * ad, ad, 2);
      return sections.exit(q, down);
    };
    const double lambda0 = (upper.front() - ac).dot(ad), lambda1 = (upper.back() - ac).dot(ad);
    std::vector<double> exits;
    for (double l = lambda0; l <= lambda1; l += 0.005 * H) exits.push_back(down_exit(l));
    std::nth_element(exits.begin(), exits.begin() + exits.size() / 2, exits.end());
    const double median_exit = exits[exits.size() / 2];
    double root_lambda = lambda1;
    for (double l = lambda1; l <= lambda1 + 0.2 * H; l += 0.0025 * H) {
      root_lambda = l;
      if (down_exit(l) > 2.0 * median_exit) break;
    }
    const double root_u = wrist_u + 0.21 * H;
    // The shoulder joint lies on the upper-arm axis near the armpit: outward
    // of it for a horizontal arm, inward for a hanging one (the armpit of a
    // hanging arm is met farther down the arm): offset (-0.9% + 4.3% sin a) of
    // the height, a the angle of the upper arm below the horizontal.
    const double sin_a = std::clamp(ad.y(), -1.0, 1.0);  // ad points up the arm toward the body
    const double offset = (shoulder_offset + shoulder_slope * sin_a) * H;
    const Vector3d shoulder = ac + (root_lambda + offset) * ad;
    // Elbow: 51% of the way from the shoulder to the wrist along the arm, centred.
    {
      // Along the arm chain from the wrist, the arc length to the shoulder's
      // nearest chain point, then 49% of it from the wrist.
      double s_sh = L - root_u, best = kInf;
      for (double t = 0; t <= L - wrist_u; t += 0.0025 * H)
        if ((arm.at(t) - shoulder).norm() < best) best = (arm.at(t) - shoulder).norm(), s_sh = t;
      const double se = (L - wrist_u) - 0.49 * ((L - wrist_u) - s_sh);
      set(side + "elbow", sections.centre(arm.at(se), arm.tangent(se, 0.02 * H)));
    }
    set(side + "wrist", wrist);
    s.joints[s.find(side + "wrist")].end = arm.p.back();  // the hand's tip on the arm's line
    set(side + "shoulder", shoulder);
    shoulder_mid += 0.5 * shoulder;

    // Leg: hip node -> knee -> ankle -> toe node, extended to the toe tip.
    Polyline leg = chain({side + "knee", side + "ankle"});
    std::vector<Vector3d> thigh, shin;
    Polyline centred;
    for (double t = 0; t <= leg.length(); t += 0.01 * H) {
      const Vector3d c = sections.centre(leg.at(t), up);
      const double h = (c.y() - floor_y) / H;
      if (h > 0.3 && c.y() < crotch_y - 0.02 * H) thigh.push_back(c);
      if (h > 0.10 && h < 0.22) shin.push_back(c);
    }
    if (thigh.size() < 2 || shin.size() < 2)
      throw SolverError("skeleton embedding: the " + std::string(side == "l_" ? "left" : "right") +
                        " leg chain does not span the thigh and the shin; the body may not be a standing human");
    const auto [tc, td] = fit_line(thigh, up);
    const auto [sc, sd] = fit_line(shin, up);
    auto on_line = [](const Vector3d& c, const Vector3d& d, double y) { return Vector3d(c + (y - c.y()) / d.y() * d); };
    const Vector3d hip = on_line(tc, td, crotch_y + hip_offset * H);
    const Vector3d ankle = on_line(sc, sd, floor_y + 0.044 * H);
    // Knee: 51% of the way from the hip to the ankle (by height), centred horizontally.
    const double knee_y = hip.y() + 0.51 * (ankle.y() - hip.y());
    Vector3d knee = on_line(tc, td, knee_y);
    knee = sections.centre(knee, up);
    // Toe: the foot's tip, forward of the ankle, 2.5% of the height back.
    const Vector3d fwd(0, 0, 1);
    const Vector3d toe_tip = tip(node(side + "toe"), fwd, 0.15 * H);
    Vector3d toe(ankle.x(), floor_y + 0.017 * H, toe_tip.z() - 0.025 * H);
    toe.x() = sections.centre(Vector3d(toe_tip.x(), floor_y + 0.017 * H, toe.z()), fwd).x();
    set(side + "hip", hip);
    set(side + "knee", knee);
    set(side + "ankle", ankle);
    set(side + "toe", toe);
    // The leaf's tip (the End Site of a written BVH): the foot's front at the toe's height.
    s.joints[s.find(side + "toe")].end = Vector3d(toe.x(), toe.y(), toe_tip.z());
    hip_mid += 0.5 * hip;
  }
  // Spine: pelvis 2% of the height above the hips, neck 3.3% above the
  // shoulders, head 9.4% below the top; spine joints at fixed fractions
  // between pelvis and neck; each centred front to back in the body.
  const double top_y = floor_y + H;
  auto centre_z = [&](Vector3d p) {
    const double f = sections.exit(p, Vector3d(0, 0, 1)), b = sections.exit(p, Vector3d(0, 0, -1));
    if (std::isfinite(f) && std::isfinite(b)) p.z() += 0.5 * (f - b);
    return p;
  };
  const Vector3d pelvis = centre_z(Vector3d(hip_mid.x(), hip_mid.y() + 0.022 * H, hip_mid.z()));
  const Vector3d neck = sections.centre(Vector3d(pelvis.x(), shoulder_mid.y() + 0.033 * H, shoulder_mid.z()), up);
  const Vector3d head = sections.centre(Vector3d(neck.x(), top_y - 0.094 * H, neck.z()), up);
  set("pelvis", pelvis);
  set("neck", neck);
  set("head", head);
  s.joints[s.find("head")].end = Vector3d(head.x(), top_y, head.z());
  const double f[3] = {0.20, 0.43, 0.69};
  const char* names[3] = {"spine_1", "spine_2", "spine_3"};
  for (int k = 0; k < 3; ++k) set(names[k], centre_z(pelvis + f[k] * (neck - pelvis)));
  s.has_positions = true;
  return s;
}

}  // namespace tryon::rig::internal
