// MakeHuman's shape space (docs/reshape.md, "Population").
#include "tryon/reshape/makehuman.h"

#include "tryon/core/atomic_file.h"
#include "tryon/core/errors.h"
#include "tryon/core/random.h"
#include "tryon/io/mesh_io.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <random>
#include <set>

namespace tryon::reshape {

namespace {
namespace fs = std::filesystem;

constexpr double kDecimetre = 0.1;

const char* const kGenders[] = {"female", "male"};
const char* const kAges[] = {"young", "old"};
const char* const kMuscles[] = {"minmuscle", "averagemuscle", "maxmuscle"};
const char* const kWeights[] = {"minweight", "averageweight", "maxweight"};
const char* const kRaces[] = {"african", "asian", "caucasian"};
const char* const kMeasures[] = {"neck-circ",       "neck-height",      "upperarm-circ",  "upperarm-length",
                                 "lowerarm-length", "wrist-circ",       "frontchest-dist", "bust-circ",
                                 "underbust-circ",  "waist-circ",       "napetowaist-dist", "waisttohip-dist",
                                 "shoulder-dist",   "hips-circ",        "upperleg-height", "thigh-circ",
                                 "lowerleg-height", "calf-circ",        "knee-circ",      "ankle-circ"};

/// The target names the population needs (paths under targets/, no extension).
std::vector<std::string> needed_targets() {
  std::vector<std::string> names;
  for (const char* g : kGenders)
    for (const char* a : kAges) {
      for (const char* r : kRaces) names.push_back(std::string("macrodetails/") + r + "-" + g + "-" + a);
      for (const char* m : kMuscles)
        for (const char* w : kWeights) {
          const std::string stem = std::string(g) + "-" + a + "-" + m + "-" + w;
          names.push_back("macrodetails/universal-" + stem);
          names.push_back("macrodetails/height/" + stem + "-minheight");
          names.push_back("macrodetails/height/" + stem + "-maxheight");
          names.push_back("macrodetails/proportions/" + stem + "-uncommonproportions");
          names.push_back("macrodetails/proportions/" + stem + "-idealproportions");
        }
    }
  for (const char* m : kMeasures) {
    names.push_back(std::string("measure/measure-") + m + "-decr");
    names.push_back(std::string("measure/measure-") + m + "-incr");
  }
  return names;
}

/// A target file: '#' comment lines, then "index dx dy dz" per line (decimetres).
MakehumanTarget read_target(const fs::path& path, int num_vertices) {
  const std::string text = read_file_to_string(path);
  MakehumanTarget t;
  const char* p = text.data();
  const char* end = p + text.size();
  int line = 0;
  while (p < end) {
    const char* eol = std::find(p, end, '\n');
    ++line;
    const char* q = p;
    while (q < eol && (*q == ' ' || *q == '\t' || *q == '\r')) ++q;
    if (q < eol && *q != '#') {
      int index = -1;
      double d[3];
      auto r = std::from_chars(q, eol, index);
      bool ok = r.ec == std::errc();
      q = r.ptr;
      for (int k = 0; ok && k < 3; ++k) {
        while (q < eol && (*q == ' ' || *q == '\t')) ++q;
        auto rd = std::from_chars(q, eol, d[k]);
        ok = rd.ec == std::errc();
        q = rd.ptr;
      }
      if (!ok) throw InvalidInput(path.string() + ":" + std::to_string(line) + ": expected \"index dx dy dz\"");
      if (index < 0 || index >= num_vertices)
        throw InvalidInput(path.string() + ":" + std::to_string(line) + ": vertex " + std::to_string(index) +
                           ", base.obj has " + std::to_string(num_vertices));
      if (!std::isfinite(d[0]) || !std::isfinite(d[1]) || !std::isfinite(d[2]))
        throw InvalidInput(path.string() + ":" + std::to_string(line) + ": offset is not finite");
      t.vertex.push_back(index);
      t.offset.emplace_back(d[0] * kDecimetre, d[1] * kDecimetre, d[2] * kDecimetre);
    }
    p = eol + 1;
  }
  return t;
}

void check_unit(double v, const char* name, double lo, double hi) {
  if (!(v >= lo && v <= hi))
    throw InvalidInput(std::string("MakeHuman ") + name + " = " + std::to_string(v) + " is outside [" +
                       std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

/// MakeHuman's three-way split of a [0, 1] slider into min / average / max
/// weights (human.py: below 0.5 min = 1 - 2v, above max = 2v - 1, average the rest).
std::array<double, 3> three_way(double v) {
  if (v < 0.5) return {1 - 2 * v, 2 * v, 0.0};
  return {0.0, 2 - 2 * v, 2 * v - 1};
}

}  // namespace

MakehumanData read_makehuman_data(const fs::path& dir) {
  MakehumanData data;
  io::MeshReadOptions options;
  options.scale = kDecimetre;
  const TriangleMesh base = io::read_mesh(dir / "base.obj", options);
  data.V_base = base.V;
  int body_group = -1;
  for (std::size_t g = 0; g < base.group_names.size(); ++g)
    if (base.group_names[g] == "body") body_group = static_cast<int>(g);
  if (body_group < 0) throw InvalidInput((dir / "base.obj").string() + ": no group \"body\"");
  // Compact the body group's vertices in file order (as io::read_mesh with groups {"body"} does).
  std::vector<int> new_index(base.num_vertices(), -1);
  std::vector<int> faces;
  for (int f = 0; f < base.num_faces(); ++f)
    if (base.face_group[f] == body_group) {
      faces.push_back(f);
      for (int k = 0; k < 3; ++k) new_index[base.F(f, k)] = 0;
    }
  for (int v = 0; v < base.num_vertices(); ++v)
    if (new_index[v] == 0) {
      new_index[v] = static_cast<int>(data.body_vertices.size());
      data.body_vertices.push_back(v);
    }
  data.F_body.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (std::size_t i = 0; i < faces.size(); ++i)
    for (int k = 0; k < 3; ++k) data.F_body(static_cast<Eigen::Index>(i), k) = new_index[base.F(faces[i], k)];

  const std::vector<std::string> names = needed_targets();
  std::vector<MakehumanTarget> targets(names.size());
  tbb::parallel_for(std::size_t(0), names.size(), [&](std::size_t i) {
    targets[i] = read_target(dir / "targets" / (names[i] + ".target"), base.num_vertices());
  });
  for (std::size_t i = 0; i < names.size(); ++i) data.targets.emplace(names[i], std::move(targets[i]));
  return data;
}

std::vector<std::pair<std::string, double>> makehuman_target_weights(const MakehumanShape& s) {
  check_unit(s.gender, "gender", 0, 1);
  check_unit(s.age, "age", 0.5, 1);
  check_unit(s.muscle, "muscle", 0, 1);
  check_unit(s.weight, "weight", 0, 1);
  check_unit(s.height, "height", 0, 1);
  check_unit(s.proportions, "proportions", 0, 1);
  check_unit(s.african, "african", 0, 1);
  check_unit(s.asian, "asian", 0, 1);
  check_unit(s.caucasian, "caucasian", 0, 1);
  const double race_sum = s.african + s.asian + s.caucasian;
  if (std::abs(race_sum - 1) > 1e-9) throw InvalidInput("MakeHuman african + asian + caucasian must be 1");
  // Per-variable weights of each name part (MakeHuman human.py):
  const double gender[2] = {1 - s.gender, s.gender};
  const double age[2] = {2 - 2 * s.age, 2 * s.age - 1};  // adults: young = 1 - old, old = 2 age - 1
  const auto muscle = three_way(s.muscle), weight = three_way(s.weight);
  const auto height = three_way(s.height), proportions = three_way(s.proportions);
  const double race[3] = {s.african, s.asian, s.caucasian};
  std::vector<std::pair<std::string, double>> w;
  auto add = [&](std::string name, double value) {
    if (value > 0) w.emplace_back(std::move(name), value);
  };
  for (int g = 0; g < 2; ++g)
    for (int a = 0; a < 2; ++a) {
      // The ethnic targets carry gender x age x race (modifier group "macrodetails").
      for (int r = 0; r < 3; ++r)
        add(std::string("macrodetails/") + kRaces[r] + "-" + kGenders[g] + "-" + kAges[a], race[r] * gender[g] * age[a]);
      for (int m = 0; m < 3; ++m)
        for (int wt = 0; wt < 3; ++wt) {
          const double base = gender[g] * age[a] * muscle[m] * weight[wt];
          const std::string stem = std::string(kGenders[g]) + "-" + kAges[a] + "-" + kMuscles[m] + "-" + kWeights[wt];
          add("macrodetails/universal-" + stem, base);
          // Height and proportions have no target for their average value.
          add("macrodetails/height/" + stem + "-minheight", base * height[0]);
          add("macrodetails/height/" + stem + "-maxheight", base * height[2]);
          add("macrodetails/proportions/" + stem + "-uncommonproportions", base * proportions[0]);
          add("macrodetails/proportions/" + stem + "-idealproportions", base * proportions[2]);
        }
    }
  for (const auto& [measure, v] : s.measures) {
    const std::string& name = measure;  // a lambda may not capture a structured binding before C++20
    if (std::find_if(std::begin(kMeasures), std::end(kMeasures), [&](const char* m) { return name == m; }) ==
        std::end(kMeasures))
      throw InvalidInput("unknown MakeHuman measurement modifier \"" + name + "\"");
    check_unit(v, ("measure " + name).c_str(), -1, 1);
    if (v < 0) add("measure/measure-" + name + "-decr", -v);
    if (v > 0) add("measure/measure-" + name + "-incr", v);
  }
  return w;
}

MatrixX3dR makehuman_vertices(const MakehumanData& data, const MakehumanShape& shape) {
  MatrixX3dR V = data.V_base;
  for (const auto& [name, w] : makehuman_target_weights(shape)) {
    const auto it = data.targets.find(name);
    if (it == data.targets.end()) throw InvalidInput("MakeHuman target " + name + " was not loaded");
    const MakehumanTarget& t = it->second;
    for (std::size_t i = 0; i < t.vertex.size(); ++i) V.row(t.vertex[i]) += w * t.offset[i].transpose();
  }
  double floor_y = std::numeric_limits<double>::infinity();
  for (int v : data.body_vertices) floor_y = std::min(floor_y, V(v, 1));
  V.col(1).array() -= floor_y;
  return V;
}

TriangleMesh makehuman_body_mesh(const MakehumanData& data, const MatrixX3dR& V_all) {
  TRYON_ASSERT(V_all.rows() == data.V_base.rows(), "a full MakeHuman vertex list");
  TriangleMesh m;
  m.V.resize(static_cast<Eigen::Index>(data.body_vertices.size()), 3);
  for (std::size_t i = 0; i < data.body_vertices.size(); ++i)
    m.V.row(static_cast<Eigen::Index>(i)) = V_all.row(data.body_vertices[i]);
  m.F = data.F_body;
  return m;
}

MakehumanShape random_makehuman_adult(std::mt19937_64& rng) {
  MakehumanShape s;
  const bool male = uniform01(rng) < 0.5;
  const double g = 0.15 * uniform01(rng);
  s.gender = male ? 1 - g : g;
  s.age = 0.5 + 0.3 * uniform01(rng);  // 25 to 64 years
  s.muscle = clipped_normal(rng, 0.5, 0.15, 0.1, 0.9);
  s.weight = clipped_normal(rng, 0.5, 0.15, 0.1, 0.9);
  s.height = clipped_normal(rng, 0.5, 0.15, 0.1, 0.9);
  s.proportions = clipped_normal(rng, 0.5, 0.2, 0, 1);
  // Uniform on the simplex: normalised exponential deviates.
  double e[3];
  for (double& x : e) x = -std::log(1.0 - uniform01(rng));
  const double sum = e[0] + e[1] + e[2];
  s.african = e[0] / sum;
  s.asian = e[1] / sum;
  s.caucasian = 1 - s.african - s.asian;
  if (s.caucasian < 0) s.caucasian = 0;
  for (const char* m : kMeasures) s.measures[m] = clipped_normal(rng, 0, 0.15, -0.4, 0.4);
  return s;
}

std::vector<MakehumanShape> sample_makehuman_shapes(int count, std::uint64_t seed) {
  if (count < 1 || count > 100000)
    throw InvalidInput("MakeHuman population count " + std::to_string(count) + " is outside [1, 100000]");
  std::mt19937_64 rng(seed);
  std::vector<MakehumanShape> shapes;
  shapes.reserve(count);
  for (int i = 0; i < count; ++i) shapes.push_back(random_makehuman_adult(rng));
  return shapes;
}

}  // namespace tryon::reshape
