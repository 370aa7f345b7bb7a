#include "tryon/body/mannequin.h"

#include "tryon/body/measure.h"
#include "tryon/core/errors.h"
#include "tryon/core/random.h"

#include "body_template.h"
#include "interp.h"
#include "surface_mesher.h"
#include "template_cache.h"
#include "template_field.h"

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include <cmath>
#include <iomanip>
#include <map>
#include <mutex>
#include <random>
#include <sstream>

namespace tryon::body {

namespace {

using Eigen::Vector3d;

std::string fmt(double v, int digits = 3) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

void check_range(const char* name, double v, double lo, double hi) {
  if (!std::isfinite(v) || v < lo || v > hi)
    throw InvalidInput(std::string(name) + " = " + fmt(v) + " m is outside the accepted range [" + fmt(lo, 2) + ", " +
                       fmt(hi, 2) + "] m");
}

void check_ratio(const char* num, double a, const char* den, double b, double lo, double hi) {
  const double r = a / b;
  if (r < lo || r > hi)
    throw InvalidInput(std::string(num) + " / " + den + " = " + fmt(r) + " is outside the accepted range [" +
                       fmt(lo, 2) + ", " + fmt(hi, 2) + "] (" + num + " " + fmt(a) + " m, " + den + " " + fmt(b) +
                       " m)");
}

struct Style {
  double calf = 1, thigh = 1, neck = 1, head = 1;
};

Style style_from_seed(std::uint64_t seed) {
  Style s;
  if (seed == 0) return s;
  std::mt19937_64 rng(seed);
  auto factor = [&] { return 1.0 + 0.05 * (2.0 * uniform01(rng) - 1.0); };
  s.calf = factor();
  s.thigh = factor();
  s.neck = factor();
  s.head = factor();
  return s;
}

// Solves for the two free slopes of a map that is affine in them, so that
// value(y0) = t0 and value(y1) = t1 (Cramer's rule on the basis values).
Eigen::Vector2d solve_two(const Eigen::Matrix2d& m, const Eigen::Vector2d& rhs) {
  return m.fullPivLu().solve(rhs);
}

// The template surface at this face count (seconds: marching tetrahedra, then remeshing).
TriangleMesh build_template_mesh(int target_faces) {
  // Grid fine enough for the thinnest features (wrists, mitten thickness,
  // the gap between the thighs) whatever the final resolution.
  const double area_estimate = 1.7;
  const double edge = std::sqrt(4.0 * area_estimate / (std::sqrt(3.0) * target_faces));
  const double h = std::min(0.010, std::max(0.004, 0.6 * edge));
  const TriangleMesh raw =
      internal::marching_tetrahedra(internal::template_field, internal::template_box(2.5 * h), h);
  return internal::remesh_to_face_count(raw, target_faces, [](TriangleMesh& m, const std::vector<bool>&) {
    for (int v = 0; v < m.num_vertices(); ++v)
      m.V.row(v) = internal::project_to_level(m.V.row(v).transpose(), 0.0).transpose();
  });
}

// The template around its surface: extent and the strips of the girth levels.
std::shared_ptr<internal::BodyTemplate> template_from_mesh(TriangleMesh mesh) {
  auto tmpl = std::make_shared<internal::BodyTemplate>();
  tmpl->mesh = std::move(mesh);
  tmpl->floor0 = tmpl->mesh.V.col(1).minCoeff();
  tmpl->top0 = tmpl->mesh.V.col(1).maxCoeff();
  for (int l = 0; l < 3; ++l) {
    const double y = internal::kLevelHeights[l];
    TriangleMesh strip;
    strip.V = tmpl->mesh.V;
    std::vector<int> faces;
    for (int f = 0; f < tmpl->mesh.num_faces(); ++f) {
      int above = 0;
      for (int c = 0; c < 3; ++c) above += tmpl->mesh.V(tmpl->mesh.F(f, c), 1) >= y;
      if (above == 1 || above == 2) faces.push_back(f);
    }
    strip.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
    for (std::size_t i = 0; i < faces.size(); ++i) strip.F.row(static_cast<Eigen::Index>(i)) = tmpl->mesh.F.row(faces[i]);
    remove_unreferenced_vertices(strip);
    tmpl->level_strips[l] = std::move(strip);
  }
  return tmpl;
}

// Mean over the sides of the joint-chain lengths hip-knee-ankle or shoulder-elbow-wrist.
double chain_length(const internal::BodyMap& map, const char* a, const char* b, const char* c) {
  const auto& j = internal::template_joints();
  double total = 0;
  for (const char* side : {"l_", "r_"}) {
    const Vector3d pa = map.apply(j[internal::template_joint_index(std::string(side) + a)].position);
    const Vector3d pb = map.apply(j[internal::template_joint_index(std::string(side) + b)].position);
    const Vector3d pc = map.apply(j[internal::template_joint_index(std::string(side) + c)].position);
    total += (pa - pb).norm() + (pb - pc).norm();
  }
  return total / 2;
}

}  // namespace

namespace internal {

std::shared_ptr<const BodyTemplate> body_template(int target_faces, const std::filesystem::path& cache_folder) {
  static std::mutex mutex;
  static std::map<int, std::shared_ptr<const BodyTemplate>> cache;
  std::lock_guard<std::mutex> lock(mutex);
  auto it = cache.find(target_faces);
  if (it != cache.end()) return it->second;
  const std::string name =
      "body-v" + std::to_string(kTemplateGeneratorVersion) + "-f" + std::to_string(target_faces) + ".tpl";
  std::vector<TriangleMesh> meshes = cached_template_meshes(
      cache_folder, name, 1, [&] { return std::vector<TriangleMesh>{build_template_mesh(target_faces)}; });
  auto tmpl = template_from_mesh(std::move(meshes.front()));
  cache.emplace(target_faces, tmpl);
  return tmpl;
}

BodyMap calibrate_body_map(const BodyTemplate& tmpl, const BodyParameters& p, std::uint64_t seed) {
  const Style style = style_from_seed(seed);
  const std::array<double, 3> targets = {p.hip_girth, p.waist_girth, p.chest_girth};
  std::array<double, 3> g = {1, 1, 1};
  // First guess from the template's own girths.
  for (int l = 0; l < 3; ++l) {
    const double g0 = horizontal_girth(tmpl.level_strips[l], kLevelHeights[l]);
    g[l] = targets[l] / g0;
  }
  double leg_target = p.leg_length;
  BodyMap map;
  for (int iteration = 0; iteration < 60; ++iteration) {
    map = BodyMap();
    map.g_heights = {0.25, 0.68, kLevelHeights[0], kLevelHeights[1], kLevelHeights[2], 1.40, 1.53, 1.65};
    map.g_values = {style.calf, style.thigh, g[0], g[1], g[2], g[2], style.neck, style.head};
    // A: the shoulder joint at half the shoulder width, the wrist one arm length further.
    const double g_arm = map.girth_factor(kArmY);
    const double xs = map.g_x(kShoulderX, g_arm), xw = map.g_x(kWristX, g_arm);
    map.knot0 = 0.09;
    map.knot1 = xs;
    map.knot2 = xw + 0.03;
    auto arm_at = [&](double a, double b, double u) {
      BodyMap m = map;
      m.arm_a = a;
      m.arm_b = b;
      return m.arm_x(u);
    };
    {
      // arm_x is affine in (a, b): value = c + a * da + b * db.
      auto basis = [&](double u) {
        const double c = arm_at(0, 0, u);
        return Eigen::Vector3d(c, arm_at(1, 0, u) - c, arm_at(0, 1, u) - c);
      };
      const Eigen::Vector3d bs = basis(xs), bw = basis(xw);
      Eigen::Matrix2d m;
      m << bs[1], bs[2], bw[1] - bs[1], bw[2] - bs[2];
      const Eigen::Vector2d ab = solve_two(m, Eigen::Vector2d(p.shoulder_width / 2 - bs[0], p.arm_length - (bw[0] - bs[0])));
      map.arm_a = ab[0];
      map.arm_b = ab[1];
    }
    // Y: floor to 0, top to the height, hip minus ankle to the leg target.
    map.floor0 = tmpl.floor0;
    map.k_f = p.height / (tmpl.top0 - tmpl.floor0);
    map.y_knot1 = kAnkleY + kLengthRamp;
    map.y_knot2 = kHipJointY - kLengthRamp;
    {
      auto y_at = [&](double kl, double ku, double y) {
        BodyMap m = map;
        m.k_l = kl;
        m.k_u = ku;
        return m.map_y(y);
      };
      auto basis = [&](double y) {
        const double c = y_at(0, 0, y);
        return Eigen::Vector3d(c, y_at(1, 0, y) - c, y_at(0, 1, y) - c);
      };
      const Eigen::Vector3d bh = basis(kHipJointY), ba = basis(kAnkleY), bt = basis(tmpl.top0);
      Eigen::Matrix2d m;
      m << bh[1] - ba[1], bh[2] - ba[2], bt[1], bt[2];
      const Eigen::Vector2d k = solve_two(m, Eigen::Vector2d(leg_target - (bh[0] - ba[0]), p.height - bt[0]));
      map.k_l = k[0];
      map.k_u = k[1];
    }
    if (!(map.arm_a > 0.2 && map.arm_b > 0.2 && map.k_l > 0.3 && map.k_u > 0.3))
      throw InvalidInput("body parameters are inconsistent (shoulder_width " + fmt(p.shoulder_width) + " m, arm_length " +
                         fmt(p.arm_length) + " m, leg_length " + fmt(p.leg_length) + " m, height " + fmt(p.height) +
                         " m): the generator cannot build this proportion");
    // Measure and correct.
    double worst = std::abs(chain_length(map, "hip", "knee", "ankle") - p.leg_length);
    leg_target += p.leg_length - chain_length(map, "hip", "knee", "ankle");
    for (int l = 0; l < 3; ++l) {
      TriangleMesh strip = tmpl.level_strips[l];
      for (int v = 0; v < strip.num_vertices(); ++v) strip.V.row(v) = map.apply(strip.V.row(v).transpose()).transpose();
      const double girth = horizontal_girth(strip, map.map_y(kLevelHeights[l]));
      TRYON_ASSERT(girth > 0, "calibrate_body_map: a girth level misses the template");
      worst = std::max(worst, std::abs(girth - targets[l]));
      g[l] *= targets[l] / girth;
    }
    if (worst < 2e-5) break;
  }
  return map;
}

}  // namespace internal

BodyParameters default_body_parameters() { return BodyParameters(); }

const std::array<BodyParameterField, 7>& body_parameter_fields() {
  static const std::array<BodyParameterField, 7> fields = {{{"height", &BodyParameters::height},
                                                            {"shoulder_width", &BodyParameters::shoulder_width},
                                                            {"chest_girth", &BodyParameters::chest_girth},
                                                            {"waist_girth", &BodyParameters::waist_girth},
                                                            {"hip_girth", &BodyParameters::hip_girth},
                                                            {"arm_length", &BodyParameters::arm_length},
                                                            {"leg_length", &BodyParameters::leg_length}}};
  return fields;
}

void check_body_parameters(const BodyParameters& p) {
  check_range("height", p.height, 1.40, 2.10);
  check_range("shoulder_width", p.shoulder_width, 0.17 * 1.40, 0.27 * 2.10);
  check_range("chest_girth", p.chest_girth, 0.70, 1.50);
  check_range("waist_girth", p.waist_girth, 0.55, 1.45);
  check_range("hip_girth", p.hip_girth, 0.75, 1.50);
  check_range("arm_length", p.arm_length, 0.27 * 1.40, 0.36 * 2.10);
  check_range("leg_length", p.leg_length, 0.42 * 1.40, 0.53 * 2.10);
  check_ratio("shoulder_width", p.shoulder_width, "height", p.height, 0.17, 0.27);
  check_ratio("arm_length", p.arm_length, "height", p.height, 0.27, 0.36);
  check_ratio("leg_length", p.leg_length, "height", p.height, 0.42, 0.53);
  check_ratio("waist_girth", p.waist_girth, "hip_girth", p.hip_girth, 0.60, 1.25);
  check_ratio("chest_girth", p.chest_girth, "waist_girth", p.waist_girth, 0.85, 1.60);
  check_ratio("chest_girth", p.chest_girth, "hip_girth", p.hip_girth, 0.75, 1.35);
  check_ratio("chest_girth", p.chest_girth, "height", p.height, 0.42, 0.80);
  check_ratio("hip_girth", p.hip_girth, "height", p.height, 0.45, 0.80);
  check_ratio("chest_girth", p.chest_girth, "shoulder_width", p.shoulder_width, 1.9, 3.4);
}

int Mannequin::find_joint(const std::string& name) const {
  for (std::size_t i = 0; i < joints.size(); ++i)
    if (joints[i].name == name) return static_cast<int>(i);
  return -1;
}

Mannequin generate_mannequin(const BodyParameters& parameters, const MannequinOptions& options) {
  check_body_parameters(parameters);
  if (options.target_faces < 1000 || options.target_faces > 600000)
    throw InvalidInput("faces = " + std::to_string(options.target_faces) +
                       " is outside the accepted range [1000, 600000]");
  const auto tmpl = internal::body_template(options.target_faces, options.template_cache);
  auto map = std::make_shared<internal::BodyMap>(internal::calibrate_body_map(*tmpl, parameters, options.seed));

  Mannequin out;
  out.parameters = parameters;
  out.seed = options.seed;
  out.mesh.F = tmpl->mesh.F;
  out.mesh.V.resize(tmpl->mesh.num_vertices(), 3);
  for (int v = 0; v < tmpl->mesh.num_vertices(); ++v)
    out.mesh.V.row(v) = map->apply(tmpl->mesh.V.row(v).transpose()).transpose();
  const auto& tj = internal::template_joints();
  for (const auto& j : tj) {
    Joint joint;
    joint.name = j.name;
    joint.parent = j.parent ? internal::template_joint_index(j.parent) : -1;
    joint.position = map->apply(j.position);
    out.joints.push_back(joint);
  }
  out.hip_level = map->map_y(internal::kLevelHeights[0]);
  out.waist_level = map->map_y(internal::kLevelHeights[1]);
  out.chest_level = map->map_y(internal::kLevelHeights[2]);
  out.map = std::move(map);
  return out;
}

std::string joints_to_json(const Mannequin& m) {
  nlohmann::ordered_json j;
  j["name"] = "tryon-mannequin";
  j["frame"] = "metres; y up; the character faces +z, so its left is +x; bind pose: T-pose";
  j["parameters"] = {{"height", m.parameters.height},           {"shoulder_width", m.parameters.shoulder_width},
                     {"chest_girth", m.parameters.chest_girth}, {"waist_girth", m.parameters.waist_girth},
                     {"hip_girth", m.parameters.hip_girth},     {"arm_length", m.parameters.arm_length},
                     {"leg_length", m.parameters.leg_length},   {"seed", m.seed}};
  nlohmann::ordered_json joints = nlohmann::ordered_json::array();
  for (const Joint& joint : m.joints) {
    nlohmann::ordered_json e;
    e["name"] = joint.name;
    e["parent"] = joint.parent < 0 ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(m.joints[joint.parent].name);
    e["position"] = {joint.position.x(), joint.position.y(), joint.position.z()};
    joints.push_back(e);
  }
  j["joints"] = joints;
  return j.dump(2) + "\n";
}

}  // namespace tryon::body
