// The tape measure (docs/reshape.md, "Measurements").
#include "tryon/reshape/measure.h"

#include "tryon/core/atomic_file.h"
#include "tryon/core/errors.h"
#include "tryon/core/json_file.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/convex_hull_2.h>
#include <nlohmann/json.hpp>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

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
  const json j = parse_json_text(json_text, what);
  MeasureDefinition d;
  d.source_json = std::string(json_text);
  try {
    d.name = member(j, "template", what).get<std::string>();
    constexpr long long kMaxCount = 1LL << 30;  // what a TriangleMesh can index
    d.num_vertices = static_cast<int>(json_integer(member(j, "num_vertices", what), what + ": num_vertices", 4, kMaxCount));
    d.num_faces = static_cast<int>(json_integer(member(j, "num_faces", what), what + ": num_faces", 4, kMaxCount));
    for (const auto& [name, index] : member(j, "landmarks", what).items()) {
      const int i = static_cast<int>(json_integer(index, what + ": landmark \"" + name + "\"", -1, kMaxCount));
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
    if (j.contains("to_standard")) {
      const json& f = j.at("to_standard");
      if (!f.is_object()) throw InvalidInput(what + ": to_standard must be an object of parameter factors");
      for (const auto& [name, v] : f.items()) {
        // Only the landmark distances: a girth's factor would disagree with its section.
        const auto& names = parameter_names();
        const auto at = std::find(names.begin(), names.end(), name);
        if (name != "shoulder_width" && name != "arm_length" && name != "leg_length")
          throw InvalidInput(what + ": to_standard may scale shoulder_width, arm_length and leg_length, not \"" + name +
                             "\"");
        if (!v.is_number() || !(v.get<double>() >= 0.5 && v.get<double>() <= 2.0))
          throw InvalidInput(what + ": to_standard." + name + " must be a number in [0.5, 2]");
        d.to_standard[at - names.begin()] = v.get<double>();
      }
    }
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
  return bucket_faces(V, V.col(1).minCoeff(), V.col(1).maxCoeff());
}

BodyMeasurer::FaceBuckets BodyMeasurer::bucket_faces(const MatrixX3dR& V, double y_lo, double y_hi) const {
  FaceBuckets b;
  const int nf = static_cast<int>(F_.rows());
  const double body_lo = V.col(1).minCoeff(), body_hi = V.col(1).maxCoeff();
  b.y_lo = std::max(y_lo, body_lo);
  b.y_hi = std::min(y_hi, body_hi);
  if (!(b.y_lo <= b.y_hi)) {  // no plane in the range cuts the body
    b.start.assign(2, 0);
    return b;
  }
  // About 64 faces per bucket over the whole body's height.
  const double fraction = body_hi > body_lo ? (b.y_hi - b.y_lo) / (body_hi - body_lo) : 1.0;
  const int nb = std::max(1, static_cast<int>(fraction * nf / 64));
  b.y0 = b.y_lo;
  b.inv_step = b.y_hi > b.y_lo ? nb / (b.y_hi - b.y_lo) : 0;
  auto bucket = [&](double y) {
    return static_cast<int>(std::clamp((y - b.y0) * b.inv_step, 0.0, static_cast<double>(nb - 1)));
  };
  // Faces outside the range are left out (range -1).
  std::vector<std::array<int, 2>> range(static_cast<std::size_t>(nf));
  b.start.assign(nb + 1, 0);
  for (int f = 0; f < nf; ++f) {
    const double y0 = V(F_(f, 0), 1), y1 = V(F_(f, 1), 1), y2 = V(F_(f, 2), 1);
    const double lo = std::min({y0, y1, y2}), hi = std::max({y0, y1, y2});
    if (hi < b.y_lo || lo > b.y_hi) {
      range[f] = {0, -1};
      continue;
    }
    range[f] = {bucket(lo), bucket(hi)};
    for (int k = range[f][0]; k <= range[f][1]; ++k) ++b.start[k + 1];
  }
  for (int k = 0; k < nb; ++k) b.start[k + 1] += b.start[k];
  b.faces.resize(b.start[nb]);
  std::vector<int> fill(b.start.begin(), b.start.end() - 1);
  for (int f = 0; f < nf; ++f)
    for (int k = range[f][0]; k <= range[f][1]; ++k) b.faces[fill[k]++] = f;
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
  // Outside the buckets' heights: the plane misses the body (whole-body
  // buckets) or is not cut (a measure() range, which holds all its planes).
  if (!(y >= buckets.y_lo && y <= buckets.y_hi)) return s;
  const int nb = static_cast<int>(buckets.start.size()) - 1;
  const int bk = static_cast<int>(std::clamp((y - buckets.y0) * buckets.inv_step, 0.0, static_cast<double>(nb - 1)));
  // Every face the plane crosses is in bucket bk (its height range contains
  // y), so the walk's visited flags are per bucket entry, found by binary
  // search in the bucket's ascending face list: no state shared between sections.
  const int* bucket_begin = buckets.faces.data() + buckets.start[bk];
  const int* bucket_end = buckets.faces.data() + buckets.start[bk + 1];
  std::vector<char> is_visited(static_cast<std::size_t>(bucket_end - bucket_begin), 0);
  auto visited_flag = [&](int f) -> char& {
    const int* it = std::lower_bound(bucket_begin, bucket_end, f);
    TRYON_ASSERT(it != bucket_end && *it == f, "a face crossed by the plane is in the plane's bucket");
    return is_visited[static_cast<std::size_t>(it - bucket_begin)];
  };
  double best_area = -1;
  for (const int* bi = bucket_begin; bi != bucket_end; ++bi) {
    const int f0 = *bi;
    if (is_visited[static_cast<std::size_t>(bi - bucket_begin)]) continue;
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
    for (char* flag = &visited_flag(f); !*flag; flag = &visited_flag(f)) {
      *flag = 1;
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

  // The heights of the three rules' planes: only the faces there are bucketed.
  auto rule_heights = [&](const GirthRule& r) {
    const double y0 = lm(r.from).y() + r.from_offset;
    const double y1 = r.kind == GirthRule::Kind::At ? y0 : lm(r.to).y() + r.to_offset;
    return std::array<double, 2>{std::min(y0, y1), std::max(y0, y1)};
  };
  double planes_lo = std::numeric_limits<double>::infinity(), planes_hi = -planes_lo;
  for (const GirthRule* r : {&d.chest, &d.waist, &d.hip}) {
    const std::array<double, 2> h = rule_heights(*r);
    planes_lo = std::min(planes_lo, h[0]);
    planes_hi = std::max(planes_hi, h[1]);
  }
  // A margin of a millimetre, for sample heights rounded past their range's end.
  const FaceBuckets buckets = bucket_faces(V, planes_lo - 1e-3, planes_hi + 1e-3);
  // A girth rule: one section (At), or the extreme girth between two heights:
  // 17 samples (in parallel), then golden-section refinement around the best.
  auto girth = [&](const GirthRule& r) {
    // Named copies, not a structured binding: lambdas may not capture one before C++20.
    const auto heights = rule_heights(r);
    const double lo = heights[0], hi = heights[1];
    if (r.kind == GirthRule::Kind::At) return section(V, buckets, lo);
    // sign: minimise sign * girth
    const double sign = r.kind == GirthRule::Kind::MinBetween ? 1.0 : -1.0;
    constexpr int kSamples = 16;
    std::vector<GirthSection> sample(kSamples + 1);
    tbb::parallel_for(0, kSamples + 1, [&](int i) { sample[i] = section(V, buckets, lo + (hi - lo) * i / kSamples); });
    int best = 0;
    for (int i = 0; i <= kSamples; ++i)
      if (sign * sample[i].girth < sign * sample[best].girth) best = i;
    // Golden-section refinement on the bracket around the best sample.
    double a = lo + (hi - lo) * std::max(0, best - 1) / kSamples;
    double b = lo + (hi - lo) * std::min(kSamples, best + 1) / kSamples;
    const double phi = (std::sqrt(5.0) - 1) / 2;
    double c = b - phi * (b - a), e = a + phi * (b - a);
    GirthSection sc = section(V, buckets, c), se = section(V, buckets, e);
    for (int it = 0; it < 12; ++it) {
      if (sign * sc.girth < sign * se.girth) {
        b = e;
        e = c;
        se = std::move(sc);
        c = b - phi * (b - a);
        sc = section(V, buckets, c);
      } else {
        a = c;
        c = e;
        sc = std::move(se);
        e = a + phi * (b - a);
        se = section(V, buckets, e);
      }
    }
    GirthSection& refined = sign * sc.girth < sign * se.girth ? sc : se;
    // The sample itself may be better than the refinement.
    return sign * sample[best].girth < sign * refined.girth ? std::move(sample[best]) : std::move(refined);
  };
  tbb::parallel_invoke([&] { m.chest = girth(d.chest); }, [&] { m.waist = girth(d.waist); },
                       [&] { m.hip = girth(d.hip); });
  m.values[2] = m.chest.girth;
  m.values[3] = m.waist.girth;
  m.values[4] = m.hip.girth;
  m.values = m.values.cwiseProduct(d.to_standard);
  return m;
}

BodyMeasurements measure_body(const TriangleMesh& body, const MeasureDefinition& definition) {
  check_mesh(body, "body");
  return BodyMeasurer(definition, body.F).measure(body.V);
}

}  // namespace tryon::reshape
