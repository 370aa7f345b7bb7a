// The tape measure (docs/reshape.md, "Measurements").
#include "tryon/reshape/measure.h"

#include "tryon/core/atomic_file.h"
#include "tryon/core/errors.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/convex_hull_2.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

namespace tryon::reshape {

namespace internal {
std::string_view builtin_measure_json(const std::string& name);
}

const std::array<std::string, kNumParameters>& parameter_names() {
  static const std::array<std::string, kNumParameters> names = {
      "height", "shoulder_width", "chest_girth", "waist_girth", "hip_girth", "arm_length", "leg_length"};
  return names;
}

ParameterVector to_vector(const body::BodyParameters& p) {
  ParameterVector v;
  for (int i = 0; i < kNumParameters; ++i) v[i] = p.*body::body_parameter_fields()[i].member;
  return v;
}

body::BodyParameters to_parameters(const ParameterVector& v) {
  body::BodyParameters p;
  for (int i = 0; i < kNumParameters; ++i) p.*body::body_parameter_fields()[i].member = v[i];
  return p;
}

namespace {

using json = nlohmann::json;

const json& member(const json& j, const char* key, const std::string& what) {
  if (!j.is_object() || !j.contains(key)) throw InvalidInput(what + ": missing key \"" + key + "\"");
  return j.at(key);
}

std::string landmark_name(const json& j, const std::string& what, const MeasureDefinition& d) {
  if (!j.is_string()) throw InvalidInput(what + ": expected a landmark name");
  const std::string s = j.get<std::string>();
  if (!d.landmarks.count(s)) throw InvalidInput(what + ": unknown landmark \"" + s + "\"");
  return s;
}

GirthRule parse_rule(const json& j, const std::string& what, const MeasureDefinition& d) {
  GirthRule r;
  const std::string kind = member(j, "rule", what).get<std::string>();
  if (kind == "at")
    r.kind = GirthRule::Kind::At;
  else if (kind == "min_between")
    r.kind = GirthRule::Kind::MinBetween;
  else if (kind == "max_between")
    r.kind = GirthRule::Kind::MaxBetween;
  else
    throw InvalidInput(what + ": rule \"" + kind + "\" is not one of at, min_between, max_between");
  r.from = landmark_name(member(j, "from", what), what + ".from", d);
  if (j.contains("from_offset")) r.from_offset = j.at("from_offset").get<double>();
  if (r.kind != GirthRule::Kind::At) {
    r.to = landmark_name(member(j, "to", what), what + ".to", d);
    if (j.contains("to_offset")) r.to_offset = j.at("to_offset").get<double>();
  }
  if (!std::isfinite(r.from_offset) || !std::isfinite(r.to_offset) || std::abs(r.from_offset) > 1 ||
      std::abs(r.to_offset) > 1)
    throw InvalidInput(what + ": offsets must be finite and within 1 m");
  return r;
}

}  // namespace

MeasureDefinition parse_measure_definition(std::string_view json_text, const std::string& what) {
  json j;
  try {
    j = json::parse(json_text.begin(), json_text.end());
  } catch (const json::parse_error& e) {
    throw InvalidInput(what + ": not valid JSON: " + e.what());
  }
  MeasureDefinition d;
  d.source_json = std::string(json_text);
  try {
    d.name = member(j, "template", what).get<std::string>();
    d.num_vertices = member(j, "num_vertices", what).get<int>();
    d.num_faces = member(j, "num_faces", what).get<int>();
    if (d.num_vertices < 4 || d.num_faces < 4) throw InvalidInput(what + ": num_vertices and num_faces must be >= 4");
    for (const auto& [name, index] : member(j, "landmarks", what).items()) {
      const int i = index.get<int>();
      if (i < 0 || i >= d.num_vertices)
        throw InvalidInput(what + ": landmark \"" + name + "\" is vertex " + std::to_string(i) + ", the template has " +
                           std::to_string(d.num_vertices) + " vertices");
      d.landmarks[name] = i;
    }
    const json& sw = member(j, "shoulder_width", what);
    if (!sw.is_array() || sw.size() != 2) throw InvalidInput(what + ": shoulder_width must list two landmarks");
    for (int k = 0; k < 2; ++k) d.shoulder_points[k] = landmark_name(sw[k], what + ".shoulder_width", d);
    const json& arms = member(j, "arm_length", what);
    if (!arms.is_array() || arms.empty()) throw InvalidInput(what + ": arm_length must list landmark paths");
    for (const json& path : arms) {
      if (!path.is_array() || path.size() < 2) throw InvalidInput(what + ": an arm_length path needs >= 2 landmarks");
      std::vector<std::string> p;
      for (const json& n : path) p.push_back(landmark_name(n, what + ".arm_length", d));
      d.arm_paths.push_back(p);
    }
    d.crotch = landmark_name(member(j, "leg_length", what), what + ".leg_length", d);
    d.chest = parse_rule(member(j, "chest_girth", what), what + ".chest_girth", d);
    d.waist = parse_rule(member(j, "waist_girth", what), what + ".waist_girth", d);
    d.hip = parse_rule(member(j, "hip_girth", what), what + ".hip_girth", d);
  } catch (const json::exception& e) {
    throw InvalidInput(what + ": " + e.what());
  }
  return d;
}

MeasureDefinition read_measure_definition(const std::filesystem::path& path) {
  return parse_measure_definition(read_file_to_string(path), path.string());
}

std::vector<std::string> builtin_measure_definition_names() { return {"makehuman", "mannequin"}; }

MeasureDefinition builtin_measure_definition(const std::string& name) {
  for (const std::string& n : builtin_measure_definition_names())
    if (n == name) return parse_measure_definition(internal::builtin_measure_json(name), "data/measure/" + name + ".json");
  throw InvalidInput("unknown template \"" + name + "\" (built-in: makehuman, mannequin)");
}

std::optional<MeasureDefinition> recognise_template(int num_vertices, int num_faces) {
  for (const std::string& n : builtin_measure_definition_names()) {
    MeasureDefinition d = builtin_measure_definition(n);
    if (d.num_vertices == num_vertices && d.num_faces == num_faces) return d;
  }
  return std::nullopt;
}

BodyMeasurer::BodyMeasurer(MeasureDefinition definition, const MatrixX3iR& F)
    : definition_(std::move(definition)), F_(F) {
  const MeasureDefinition& d = definition_;
  if (F.rows() != d.num_faces)
    throw InvalidInput("measure definition \"" + d.name + "\" is for " + std::to_string(d.num_faces) +
                       " triangles, the body has " + std::to_string(F.rows()));
  // Edge adjacency, built once: edges keyed by their sorted vertex pair.
  std::unordered_map<std::uint64_t, int> edge_of;
  edge_of.reserve(static_cast<std::size_t>(F.rows()) * 2);
  face_edges_.resize(F.rows(), 3);
  for (int f = 0; f < F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      if (a < 0 || b < 0 || a >= d.num_vertices || b >= d.num_vertices)
        throw InvalidInput("face " + std::to_string(f) + " uses a vertex outside [0, " +
                           std::to_string(d.num_vertices) + ")");
      const std::uint64_t key = (static_cast<std::uint64_t>(std::min(a, b)) << 32) | static_cast<std::uint32_t>(std::max(a, b));
      auto [it, inserted] = edge_of.emplace(key, static_cast<int>(edge_vertices_.size()));
      if (inserted) {
        edge_vertices_.push_back({std::min(a, b), std::max(a, b)});
        edge_faces_.push_back({f, -1});
      } else {
        auto& ef = edge_faces_[it->second];
        if (ef[1] != -1)
          throw InvalidInput("face " + std::to_string(f) + ": edge (" + std::to_string(a) + ", " + std::to_string(b) +
                             ") has more than two faces; the tape measure needs a closed 2-manifold body");
        ef[1] = f;
      }
      face_edges_(f, k) = it->second;
    }
  }
  for (std::size_t e = 0; e < edge_faces_.size(); ++e)
    if (edge_faces_[e][1] == -1)
      throw InvalidInput("edge (" + std::to_string(edge_vertices_[e][0]) + ", " + std::to_string(edge_vertices_[e][1]) +
                         ") is on a boundary; the tape measure needs a closed body");
}

BodyMeasurer::FaceBuckets BodyMeasurer::bucket_faces(const MatrixX3dR& V) const {
  FaceBuckets b;
  const int nf = static_cast<int>(F_.rows());
  const double lo = V.col(1).minCoeff(), hi = V.col(1).maxCoeff();
  const int nb = std::max(1, nf / 64);
  b.y0 = lo;
  b.inv_step = hi > lo ? nb / (hi - lo) : 0;
  auto bucket = [&](double y) { return std::clamp(static_cast<int>((y - b.y0) * b.inv_step), 0, nb - 1); };
  std::vector<std::array<int, 2>> range(nf);
  b.start.assign(nb + 1, 0);
  for (int f = 0; f < nf; ++f) {
    const double y0 = V(F_(f, 0), 1), y1 = V(F_(f, 1), 1), y2 = V(F_(f, 2), 1);
    range[f] = {bucket(std::min({y0, y1, y2})), bucket(std::max({y0, y1, y2}))};
    for (int k = range[f][0]; k <= range[f][1]; ++k) ++b.start[k + 1];
  }
  for (int k = 0; k < nb; ++k) b.start[k + 1] += b.start[k];
  b.faces.resize(b.start[nb]);
  std::vector<int> fill(b.start.begin(), b.start.end() - 1);
  for (int f = 0; f < nf; ++f)
    for (int k = range[f][0]; k <= range[f][1]; ++k) b.faces[fill[k]++] = f;
  b.stamp.assign(nf, 0);
  return b;
}

GirthSection BodyMeasurer::section(const MatrixX3dR& V, double y) const { return section(V, bucket_faces(V), y); }

GirthSection BodyMeasurer::section(const MatrixX3dR& V, const FaceBuckets& buckets, double y) const {
  GirthSection s;
  s.y = y;
  auto above = [&](int v) { return V(v, 1) >= y; };
  auto crosses = [&](int e) { return above(edge_vertices_[e][0]) != above(edge_vertices_[e][1]); };
  auto point_on = [&](int e) {
    const int a = edge_vertices_[e][0], b = edge_vertices_[e][1];
    const double t = (y - V(a, 1)) / (V(b, 1) - V(a, 1));
    return Eigen::Vector2d(V(a, 0) + t * (V(b, 0) - V(a, 0)), V(a, 2) + t * (V(b, 2) - V(a, 2)));
  };
  const int nb = static_cast<int>(buckets.start.size()) - 1;
  const double fb = (y - buckets.y0) * buckets.inv_step;
  if (fb < -1 || fb > nb + 1) return s;  // the plane misses the body
  const int bk = std::clamp(static_cast<int>(fb), 0, nb - 1);
  const int id = ++buckets.section_id;
  auto visited = [&](int f) { return buckets.stamp[f] == id; };
  double best_area = -1;
  for (int bi = buckets.start[bk]; bi < buckets.start[bk + 1]; ++bi) {
    const int f0 = buckets.faces[bi];
    if (visited(f0)) continue;
    int first = -1;
    for (int k = 0; k < 3; ++k)
      if (crosses(face_edges_(f0, k))) {
        first = face_edges_(f0, k);
        break;
      }
    if (first < 0) continue;
    // Walk the contour: enter a face through one crossing edge, leave through
    // its other one (a triangle has 0 or 2 crossing edges), go to the face on
    // the other side, until the first face is reached again.
    std::vector<Eigen::Vector2d> loop;
    int f = f0, e_in = first;
    while (!visited(f)) {
      buckets.stamp[f] = id;
      int e_out = -1;
      for (int k = 0; k < 3; ++k) {
        const int e = face_edges_(f, k);
        if (e != e_in && crosses(e)) e_out = e;
      }
      TRYON_ASSERT(e_out >= 0, "a triangle crossed by a plane has two crossing edges");
      loop.push_back(point_on(e_out));
      const auto& ef = edge_faces_[e_out];
      f = ef[0] == f ? ef[1] : ef[0];
      e_in = e_out;
    }
    ++s.num_loops;
    double area = 0;  // shoelace in (x, z)
    for (std::size_t i = 0; i < loop.size(); ++i) {
      const Eigen::Vector2d& p = loop[i];
      const Eigen::Vector2d& q = loop[(i + 1) % loop.size()];
      area += p.x() * q.y() - q.x() * p.y();
    }
    area = std::abs(area) / 2;
    if (area > best_area) {
      best_area = area;
      s.torso = std::move(loop);
    }
  }
  if (s.torso.size() >= 3) {
    using K = CGAL::Exact_predicates_inexact_constructions_kernel;
    std::vector<K::Point_2> pts, hull;
    pts.reserve(s.torso.size());
    for (const Eigen::Vector2d& p : s.torso) pts.emplace_back(p.x(), p.y());
    CGAL::convex_hull_2(pts.begin(), pts.end(), std::back_inserter(hull));
    for (const K::Point_2& p : hull) s.hull.emplace_back(p.x(), p.y());
    for (std::size_t i = 0; i < s.hull.size(); ++i) s.girth += (s.hull[(i + 1) % s.hull.size()] - s.hull[i]).norm();
  }
  return s;
}

BodyMeasurements BodyMeasurer::measure(const MatrixX3dR& V) const {
  const MeasureDefinition& d = definition_;
  if (V.rows() != d.num_vertices)
    throw InvalidInput("the body has " + std::to_string(V.rows()) + " vertices, template \"" + d.name + "\" has " +
                       std::to_string(d.num_vertices));
  if (!V.allFinite()) throw InvalidInput("the body has a coordinate that is not finite");
  BodyMeasurements m;
  m.floor_y = V.col(1).minCoeff();
  m.top_y = V.col(1).maxCoeff();
  for (const auto& [name, i] : d.landmarks) m.landmarks[name] = V.row(i).transpose();
  auto lm = [&](const std::string& n) -> const Eigen::Vector3d& { return m.landmarks.at(n); };

  m.values[0] = m.top_y - m.floor_y;
  m.values[1] = (lm(d.shoulder_points[0]) - lm(d.shoulder_points[1])).norm();
  double arm = 0;
  for (const auto& path : d.arm_paths)
    for (std::size_t k = 1; k < path.size(); ++k) arm += (lm(path[k]) - lm(path[k - 1])).norm();
  m.values[5] = arm / static_cast<double>(d.arm_paths.size());
  m.values[6] = lm(d.crotch).y() - m.floor_y;

  const FaceBuckets buckets = bucket_faces(V);
  auto section = [&](const MatrixX3dR& V_, double y) { return this->section(V_, buckets, y); };
  auto girth = [&](const GirthRule& r) {
    const double y0 = lm(r.from).y() + r.from_offset;
    if (r.kind == GirthRule::Kind::At) return section(V, y0);
    double lo = std::min(y0, lm(r.to).y() + r.to_offset), hi = std::max(y0, lm(r.to).y() + r.to_offset);
    // sign: minimise sign * girth
    const double sign = r.kind == GirthRule::Kind::MinBetween ? 1.0 : -1.0;
    constexpr int kSamples = 16;
    int best = 0;
    std::vector<double> g(kSamples + 1);
    for (int i = 0; i <= kSamples; ++i) {
      g[i] = sign * section(V, lo + (hi - lo) * i / kSamples).girth;
      if (g[i] < g[best]) best = i;
    }
    // Golden-section refinement on the bracket around the best sample.
    double a = lo + (hi - lo) * std::max(0, best - 1) / kSamples;
    double b = lo + (hi - lo) * std::min(kSamples, best + 1) / kSamples;
    const double phi = (std::sqrt(5.0) - 1) / 2;
    double c = b - phi * (b - a), e = a + phi * (b - a);
    double gc = sign * section(V, c).girth, ge = sign * section(V, e).girth;
    for (int it = 0; it < 12; ++it) {
      if (gc < ge) {
        b = e;
        e = c;
        ge = gc;
        c = b - phi * (b - a);
        gc = sign * section(V, c).girth;
      } else {
        a = c;
        c = e;
        gc = ge;
        e = a + phi * (b - a);
        ge = sign * section(V, e).girth;
      }
    }
    double y_best = gc < ge ? c : e;
    if (g[best] < std::min(gc, ge)) y_best = lo + (hi - lo) * best / kSamples;  // the sample itself is better
    return section(V, y_best);
  };
  m.chest = girth(d.chest);
  m.waist = girth(d.waist);
  m.hip = girth(d.hip);
  m.values[2] = m.chest.girth;
  m.values[3] = m.waist.girth;
  m.values[4] = m.hip.girth;
  return m;
}

BodyMeasurements measure_body(const TriangleMesh& body, const MeasureDefinition& definition) {
  check_mesh(body, "body");
  return BodyMeasurer(definition, body.F).measure(body.V);
}

}  // namespace tryon::reshape
