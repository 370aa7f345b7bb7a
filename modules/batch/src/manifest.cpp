#include "tryon/batch/manifest.h"

#include "tryon/batch/feasibility.h"
#include "tryon/body/population.h"
#include "tryon/core/atomic_file.h"
#include "tryon/core/checksum.h"
#include "tryon/core/errors.h"
#include "tryon/core/json_file.h"
#include "tryon/core/random.h"
#include "tryon/motion/bvh.h"
#include "tryon/pipeline/pipeline_config.h"

#include "manifest_checker.h"
#include "manifest_yaml.h"

#include <nlohmann/json.hpp>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <limits>
#include <optional>
#include <cctype>
#include <cmath>
#include <map>
#include <random>
#include <set>
#include <sstream>

namespace tryon::batch {

namespace fs = std::filesystem;
using ojson = nlohmann::ordered_json;

namespace {

std::string join_lines(const std::vector<std::string>& problems) {
  std::string s = std::to_string(problems.size()) + (problems.size() == 1 ? " problem" : " problems") +
                  " in the manifest:";
  for (const std::string& p : problems) s += "\n  " + p;
  return s;
}


const std::vector<std::string> kParameterNames = [] {
  std::vector<std::string> names;
  for (const body::BodyParameterField& f : body::body_parameter_fields()) names.push_back(f.name);
  return names;
}();

// @pre is_parameter_name(name)
double& parameter_ref(body::BodyParameters& p, const std::string& name) {
  for (const body::BodyParameterField& f : body::body_parameter_fields())
    if (name == f.name) return p.*f.member;
  TRYON_ASSERT(false, "not a body parameter: " + name);
  return p.leg_length;
}

bool is_parameter_name(const std::string& k) {
  return std::find(kParameterNames.begin(), kParameterNames.end(), k) != kParameterNames.end();
}

std::string describe(const body::BodyParameters& p) {
  std::ostringstream s;
  s.precision(6);
  s << "height=" << p.height << " shoulder_width=" << p.shoulder_width << " chest_girth=" << p.chest_girth
    << " waist_girth=" << p.waist_girth << " hip_girth=" << p.hip_girth << " arm_length=" << p.arm_length
    << " leg_length=" << p.leg_length;
  return s.str();
}

// Reads "parameters" (a subset of the seven, the rest from `base`).
body::BodyParameters read_parameters(ManifestChecker& c, const ojson& entry, const std::string& at, body::BodyParameters base) {
  if (!entry.contains("parameters")) return base;
  const ojson& p = entry.at("parameters");
  const std::string pat = at + "/parameters";
  if (!c.check_object(p, pat, std::set<std::string>(kParameterNames.begin(), kParameterNames.end()))) return base;
  for (const std::string& n : kParameterNames)
    if (const auto v = c.number(p, n, pat)) parameter_ref(base, n) = *v;
  return base;
}

void read_file_options(ManifestChecker& c, const ojson& j, const std::string& at, double& scale,
                       std::vector<std::string>& groups) {
  if (const auto s = c.number(j, "scale", at)) {
    if (*s > 0) scale = *s;
    else c.problem(at + "/scale", "must be > 0");
  }
  groups = c.strings(j, "groups", at);
}

std::vector<BodySource> read_body(ManifestChecker& c, const ojson& e, const std::string& at) {
  std::vector<BodySource> out;
  if (!e.is_object()) {
    c.problem(at, "expected an object");
    return out;
  }
  const int kinds = static_cast<int>(e.contains("file")) + e.contains("grid") + e.contains("random");
  if (kinds > 1) {
    c.problem(at, "give one of \"file\", \"grid\", \"random\" (or only \"parameters\")");
    return out;
  }
  const auto id = c.id(e, at);
  BodySource b;
  if (id) b.id = *id;
  if (id && !e.contains("grid") && !e.contains("random")) c.declare("body", *id, at);
  if (e.contains("file")) {
    c.check_object(e, at, {"id", "file", "scale", "groups"});
    b.kind = BodySource::Kind::File;
    b.origin = "file";
    if (const auto f = c.input_file(e, at)) std::tie(b.file, b.file_sha256) = *f;
    read_file_options(c, e, at, b.scale, b.groups);
    if (id) out.push_back(b);
    return out;
  }
  b.kind = BodySource::Kind::Parameters;
  if (const auto t = c.string(e, "template", at)) {
    if (*t != "mannequin")
      c.problem(at + "/template", "unknown template \"" + *t + "\" (this build reshapes \"mannequin\", the generated body)");
  }
  if (const auto f = c.integer(e, "faces", at, 1000, 600000)) b.faces = static_cast<int>(*f);
  if (const auto s = c.integer(e, "seed", at, 0, std::numeric_limits<long long>::max()))
    b.seed = static_cast<std::uint64_t>(*s);
  const body::BodyParameters base = read_parameters(c, e, at, body::default_body_parameters());
  auto feasible = [&](const body::BodyParameters& p, const std::string& where, const std::string& what) {
    const std::string why = body_parameters_problem(p);
    if (!why.empty()) c.problem(where, what + "refused: " + why);
    return why.empty();
  };
  if (e.contains("grid")) {
    c.check_object(e, at, {"id", "grid", "parameters", "template", "faces", "seed"});
    b.origin = "grid";
    const ojson& g = e.at("grid");
    const std::string gat = at + "/grid";
    if (!c.check_object(g, gat, std::set<std::string>(kParameterNames.begin(), kParameterNames.end()))) return out;
    if (g.empty()) {
      c.problem(gat, "empty grid (give values for at least one parameter)");
      return out;
    }
    std::vector<std::pair<std::string, std::vector<double>>> axes;
    std::size_t points = 1;
    for (const auto& [k, v] : g.items()) {
      if (!is_parameter_name(k)) continue;
      const std::string kat = gat + "/" + k;
      if (!v.is_array() || v.empty()) {
        c.problem(kat, "expected a non-empty array of numbers");
        return out;
      }
      std::vector<double> values;
      for (std::size_t i = 0; i < v.size(); ++i) {
        if (!v[i].is_number()) {
          c.problem(kat + "/" + std::to_string(i), "expected a number");
          return out;
        }
        values.push_back(v[i].get<double>());
      }
      points *= values.size();
      axes.emplace_back(k, values);
    }
    if (points > 100000) {
      c.problem(gat, std::to_string(points) + " grid points (at most 100000)");
      return out;
    }
    const int width = static_cast<int>(std::to_string(points - 1).size());
    for (std::size_t n = 0; n < points; ++n) {
      body::BodyParameters p = base;
      std::size_t rest = n;
      // The last axis varies fastest.
      for (std::size_t a = axes.size(); a-- > 0;) {
        parameter_ref(p, axes[a].first) = axes[a].second[rest % axes[a].second.size()];
        rest /= axes[a].second.size();
      }
      std::string suffix = std::to_string(n);
      suffix.insert(0, static_cast<std::size_t>(width) - suffix.size(), '0');
      BodySource bn = b;
      bn.id = b.id + "-" + suffix;
      if (id) c.declare("body", bn.id, gat);
      bn.parameters = p;
      if (feasible(p, gat, "grid point " + std::to_string(n) + " (" + describe(p) + ") ") && id) out.push_back(bn);
    }
    return out;
  }
  if (e.contains("random")) {
    c.check_object(e, at, {"id", "random", "parameters", "template", "faces"});
    b.origin = "random";
    const ojson& r = e.at("random");
    const std::string rat = at + "/random";
    if (!c.check_object(r, rat, {"count", "seed", "ranges"})) return out;
    const auto count = c.integer(r, "count", rat, 1, 10000);
    if (!r.contains("count")) c.problem(rat, "missing \"count\"");
    std::uint64_t seed = 0;
    if (const auto s = c.integer(r, "seed", rat, 0, std::numeric_limits<long long>::max()))
      seed = static_cast<std::uint64_t>(*s);
    if (!count) return out;
    const int width = static_cast<int>(std::to_string(*count - 1).size());
    auto member_id = [&](long long k) {
      std::string suffix = std::to_string(k);
      suffix.insert(0, static_cast<std::size_t>(width) - suffix.size(), '0');
      return b.id + "-" + suffix;
    };
    if (id)
      for (long long k = 0; k < *count; ++k) c.declare("body", member_id(k), rat);
    if (!r.contains("ranges")) {
      // The population model of body/population.h (every member accepted by
      // check_body_parameters); still asked of the feasibility predictor.
      const std::vector<body::PopulationMember> members = body::sample_population(static_cast<int>(*count), seed);
      for (std::size_t k = 0; k < members.size(); ++k) {
        BodySource bk = b;
        bk.id = member_id(static_cast<long long>(k));
        bk.parameters = members[k].parameters;
        bk.seed = members[k].seed;
        if (feasible(bk.parameters, rat, "sample " + std::to_string(k) + " (" + describe(bk.parameters) + ") ") && id)
          out.push_back(bk);
      }
      return out;
    }
    // Uniform over the box of the ranges (other parameters from "parameters"),
    // keeping the draws the feasibility predictor accepts.
    const ojson& ranges = r.at("ranges");
    const std::string qat = rat + "/ranges";
    if (!c.check_object(ranges, qat, std::set<std::string>(kParameterNames.begin(), kParameterNames.end()))) return out;
    std::vector<std::pair<std::string, std::array<double, 2>>> box;
    for (const auto& [k, v] : ranges.items()) {
      if (!is_parameter_name(k)) continue;
      if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number() ||
          !(v[0].get<double>() <= v[1].get<double>())) {
        c.problem(qat + "/" + k, "expected [low, high] with low <= high");
        return out;
      }
      box.push_back({k, {v[0].get<double>(), v[1].get<double>()}});
    }
    std::mt19937_64 rng(seed);
    const long long max_draws = 1000 * *count;
    long long draws = 0;
    for (long long k = 0; k < *count; ++k) {
      bool found = false;
      while (!found && draws < max_draws) {
        ++draws;
        body::BodyParameters p = base;
        for (const auto& [name, lh] : box) parameter_ref(p, name) = lh[0] + uniform01(rng) * (lh[1] - lh[0]);
        if (body_parameters_problem(p).empty()) {
          BodySource bk = b;
          bk.id = member_id(k);
          bk.parameters = p;
          if (id) out.push_back(bk);
          found = true;
        }
      }
      if (!found) {
        c.problem(qat, "only " + std::to_string(k) + " of " + std::to_string(*count) + " samples accepted in " +
                           std::to_string(max_draws) + " draws: the ranges are (nearly) outside the feasible space");
        return out;
      }
    }
    return out;
  }
  c.check_object(e, at, {"id", "parameters", "template", "faces", "seed"});
  b.parameters = base;
  b.origin = "parameters";
  if (feasible(base, at + "/parameters", "") && id) out.push_back(b);
  return out;
}

std::optional<GarmentItem> read_garment_item(ManifestChecker& c, const ojson& e, const std::string& at,
                                             const std::set<std::string>& extra_keys) {
  GarmentItem it;
  std::set<std::string> allowed = extra_keys;
  if (!e.is_object()) {
    c.problem(at, "expected an object");
    return std::nullopt;
  }
  if (e.contains("file") == e.contains("type")) {
    c.problem(at, "give exactly one of \"file\" (a garment mesh) and \"type\" (shirt, trousers or suit)");
    return std::nullopt;
  }
  bool ok = true;
  if (e.contains("file")) {
    for (const char* k : {"file", "scale", "groups", "name"}) allowed.insert(k);
    c.check_object(e, at, allowed);
    it.kind = GarmentItem::Kind::File;
    if (const auto f = c.input_file(e, at)) std::tie(it.file, it.file_sha256) = *f;
    else ok = false;
    read_file_options(c, e, at, it.scale, it.groups);
    it.name = c.string(e, "name", at).value_or(fs::path(c.string(e, "file", at).value_or("garment")).stem().string());
    return ok ? std::optional<GarmentItem>(it) : std::nullopt;
  }
  for (const char* k : {"type", "ease", "faces", "name"}) allowed.insert(k);
  c.check_object(e, at, allowed);
  it.kind = GarmentItem::Kind::Generated;
  const auto t = c.string(e, "type", at);
  if (!t) return std::nullopt;
  try {
    it.type = body::parse_garment_type(*t);
  } catch (const InvalidInput& err) {
    c.problem(at + "/type", err.what());
    return std::nullopt;
  }
  if (const auto v = c.number(e, "ease", at)) it.ease = *v;
  if (const auto v = c.integer(e, "faces", at, 0, 200000)) it.faces = static_cast<int>(*v);
  body::GarmentOptions go;
  go.ease = it.ease;
  go.target_faces = it.faces;
  try {
    body::check_garment_options(it.type, go);
  } catch (const InvalidInput& err) {
    c.problem(at, err.what());
    ok = false;
  }
  it.name = c.string(e, "name", at).value_or(body::to_string(it.type));
  return ok ? std::optional<GarmentItem>(it) : std::nullopt;
}

std::optional<GarmentSet> read_garment_set(ManifestChecker& c, const ojson& e, const std::string& at) {
  if (!e.is_object()) {
    c.problem(at, "expected an object");
    return std::nullopt;
  }
  GarmentSet set;
  const auto id = c.id(e, at);
  bool ok = id.has_value();
  if (id) set.id = *id, c.declare("garment", *id, at);
  if (e.contains("items")) {
    c.check_object(e, at, {"id", "items"});
    const ojson& items = e.at("items");
    if (!items.is_array() || items.empty()) {
      c.problem(at + "/items", "expected a non-empty array of garments");
      return std::nullopt;
    }
    for (std::size_t i = 0; i < items.size(); ++i) {
      const auto it = read_garment_item(c, items[i], at + "/items/" + std::to_string(i), {});
      if (it) set.items.push_back(*it);
      else ok = false;
    }
  } else {
    const auto it = read_garment_item(c, e, at, {"id"});
    if (it) set.items.push_back(*it);
    else ok = false;
  }
  std::set<std::string> names;
  for (const GarmentItem& it : set.items)
    if (!names.insert(it.name).second)
      c.problem(at, "two garments of the set are named \"" + it.name + "\" (give each a \"name\")"), ok = false;
  return ok ? std::optional<GarmentSet>(set) : std::nullopt;
}

std::optional<MotionSource> read_motion(ManifestChecker& c, const ojson& e, const std::string& at) {
  if (!c.check_object(e, at, {"id", "file", "first", "last", "step"})) return std::nullopt;
  MotionSource m;
  const auto id = c.id(e, at);
  bool ok = id.has_value();
  if (id) m.id = *id, c.declare("motion", *id, at);
  if (!e.contains("file")) {
    c.problem(at, "missing \"file\" (a BVH motion)");
    return std::nullopt;
  }
  const auto f = c.input_file(e, at);
  if (!f) return std::nullopt;
  std::tie(m.file, m.file_sha256) = *f;
  try {
    const motion::BvhMotion bvh = motion::read_bvh(m.file);
    m.file_frames = bvh.num_frames;
  } catch (const std::exception& err) {
    c.problem(at + "/file", err.what());
    return std::nullopt;
  }
  const auto first = c.integer(e, "first", at, 0, std::numeric_limits<int>::max());
  const auto last = c.integer(e, "last", at, 0, std::numeric_limits<int>::max());
  const auto step = c.integer(e, "step", at, 1, std::numeric_limits<int>::max());
  m.first = first ? static_cast<int>(*first) : 0;
  m.last = last ? static_cast<int>(*last) : m.file_frames - 1;
  m.step = step ? static_cast<int>(*step) : 1;
  if (m.file_frames == 0) {
    c.problem(at + "/file", m.file + " has no frame");
    ok = false;
  } else if (m.last >= m.file_frames) {
    c.problem(at + "/last", "frame " + std::to_string(m.last) + " is past the end of " + m.file + " (" +
                                std::to_string(m.file_frames) + " frames, last index " +
                                std::to_string(m.file_frames - 1) + ")");
    ok = false;
  } else if (m.first > m.last) {
    c.problem(at + "/first", "first frame " + std::to_string(m.first) + " is after the last " + std::to_string(m.last));
    ok = false;
  }
  return ok ? std::optional<MotionSource>(m) : std::nullopt;
}

// "pipeline": verifier options, the executor ("animate", the default, or
// "rest-pose"), whether jobs draw their worst violation ("pictures", default
// true) and the animate pipeline's configuration ("animate", checked
// here by the pipeline's own parser, docs/pipeline.md).
std::string read_pipeline(ManifestChecker& c, const ojson& root) {
  if (!root.contains("pipeline")) return "{}";
  const ojson& p = root.at("pipeline");
  if (!c.check_object(p, "/pipeline", {"verify", "animate", "executor", "pictures"})) return "{}";
  if (p.contains("pictures") && !p.at("pictures").is_boolean()) c.problem("/pipeline/pictures", "expected true or false");
  if (p.contains("executor") &&
      !(p.at("executor").is_string() && (p.at("executor") == "animate" || p.at("executor") == "rest-pose")))
    c.problem("/pipeline/executor", "expected \"animate\" or \"rest-pose\"");
  if (p.contains("verify")) {
    const ojson& v = p.at("verify");
    if (c.check_object(v, "/pipeline/verify",
                       {"allow_contact", "clearance_threshold", "compute_clearance", "check_body_self_intersections"})) {
      for (const char* k : {"allow_contact", "compute_clearance", "check_body_self_intersections"})
        if (v.contains(k) && !v.at(k).is_boolean()) c.problem(std::string("/pipeline/verify/") + k, "expected true or false");
      if (const auto t = c.number(v, "clearance_threshold", "/pipeline/verify"))
        if (*t < 0) c.problem("/pipeline/verify/clearance_threshold", "must be >= 0 (metres)");
    }
  }
  if (p.contains("animate")) {
    if (!p.at("animate").is_object()) {
      c.problem("/pipeline/animate", "expected an object");
    } else {
      try {
        pipeline::parse_pipeline_config(nlohmann::json::parse(p.at("animate").dump()), "/pipeline/animate");
      } catch (const InvalidInput& e) {
        c.problem("/pipeline/animate", e.what());
      }
    }
  }
  // Canonical form: sorted keys, no spaces (nlohmann::json sorts).
  return nlohmann::json::parse(p.dump()).dump();
}

template <class T, class Read>
std::vector<T> read_list(ManifestChecker& c, const ojson& root, const std::string& key, Read read) {
  std::vector<T> out;
  const std::string at = "/" + key;
  if (!root.contains(key)) {
    c.problem("", "missing \"" + key + "\"");
    return out;
  }
  const ojson& list = root.at(key);
  if (!list.is_array() || list.empty()) {
    c.problem(at, "expected a non-empty array");
    return out;
  }
  for (std::size_t i = 0; i < list.size(); ++i) read(list[i], at + "/" + std::to_string(i), out);
  return out;
}

}  // namespace

ManifestError::ManifestError(std::vector<std::string> problems)
    : InvalidInput(join_lines(problems)), problems_(std::move(problems)) {}

namespace {

bool is_yaml_name(const std::string& name) {
  const std::string ext = fs::path(name).extension().string();
  return ext == ".yaml" || ext == ".yml";
}

}  // namespace

Plan plan_jobs_from_text(const std::string& text, const std::string& name, const fs::path& base_folder) {
  ojson root;
  std::map<std::string, int> lines;
  try {
    check_text_size(text, kMaxManifestBytes, name, "a manifest");
  } catch (const InvalidInput& e) {
    throw ManifestError({e.what()});
  }
  if (is_yaml_name(name)) {
    try {
      root = internal::yaml_to_json(text, name, lines);
    } catch (const InvalidInput& e) {
      throw ManifestError({e.what()});
    }
  } else {
    try {
      root = parse_ordered_json_text(text, name);
    } catch (const InvalidInput& e) {
      throw ManifestError({e.what()});
    }
    lines = json_value_lines(text);
  }
  ManifestChecker c(name, std::move(lines), base_folder);
  Plan plan;
  plan.name = fs::path(name).stem().string();
  if (c.check_object(root, "", {"format", "version", "name", "bodies", "garments", "motions", "pipeline"})) {
    if (const auto f = c.string(root, "format", ""))
      if (*f != "tryon-batch-manifest") c.problem("/format", "expected \"tryon-batch-manifest\"");
    c.integer(root, "version", "", 1, 1);
    if (const auto n = c.string(root, "name", "")) plan.name = *n;
    std::vector<std::pair<BodySource, std::string>> bodies;
    std::vector<std::pair<GarmentSet, std::string>> garments;
    std::vector<std::pair<MotionSource, std::string>> motions;
    read_list<int>(c, root, "bodies", [&](const ojson& e, const std::string& at, std::vector<int>&) {
      for (BodySource& b : read_body(c, e, at)) bodies.emplace_back(std::move(b), at);
    });
    read_list<int>(c, root, "garments", [&](const ojson& e, const std::string& at, std::vector<int>&) {
      if (auto g = read_garment_set(c, e, at)) garments.emplace_back(std::move(*g), at);
    });
    read_list<int>(c, root, "motions", [&](const ojson& e, const std::string& at, std::vector<int>&) {
      if (auto m = read_motion(c, e, at)) motions.emplace_back(std::move(*m), at);
    });
    const std::string pipeline = read_pipeline(c, root);
    // A generated garment is fitted through the generated body's map.
    for (const auto& [g, gat] : garments)
      for (const GarmentItem& it : g.items)
        if (it.kind == GarmentItem::Kind::Generated)
          for (const auto& [b, bat] : bodies)
            if (b.kind == BodySource::Kind::File)
              c.problem(gat, "garment \"" + it.name + "\" is generated, which needs a generated body, but body \"" +
                                 b.id + "\" (" + bat + ") is a file");
    for (const auto& [b, at] : bodies) plan.bodies.push_back(b.id);
    for (const auto& [g, at] : garments) plan.garments.push_back(g.id);
    for (const auto& [m, at] : motions) plan.motions.push_back(m.id);
    if (c.problems().empty()) {
      for (const auto& [b, bat] : bodies)
        for (const auto& [g, gat] : garments)
          for (const auto& [m, mat] : motions) {
            JobSpec s;
            s.body = b;
            s.garments = g;
            s.motion = m;
            s.pipeline_json = pipeline;
            s.id = job_id_of(s);
            plan.jobs.push_back(std::move(s));
          }
      std::map<std::string, const JobSpec*> ids;
      for (const JobSpec& s : plan.jobs) {
        const auto [it, inserted] = ids.emplace(s.id, &s);
        if (!inserted)
          c.problem("", "jobs (" + s.body.id + ", " + s.garments.id + ", " + s.motion.id + ") and (" +
                            it->second->body.id + ", " + it->second->garments.id + ", " + it->second->motion.id +
                            ") have the same id " + s.id);
      }
    }
  }
  if (!c.problems().empty()) throw ManifestError(c.problems());
  plan.manifest_sha256 = sha256_hex(text);
  return plan;
}

Plan plan_jobs(const fs::path& manifest) {
  // The size is checked before the file is read into memory.
  std::error_code ec;
  const std::uintmax_t size = fs::file_size(manifest, ec);
  if (!ec && size > kMaxManifestBytes)
    throw ManifestError({manifest.string() + ": a manifest of " + std::to_string(size) +
                         " bytes is larger than the limit of " + std::to_string(kMaxManifestBytes) + " bytes"});
  const std::string text = read_file_to_string(manifest);
  const fs::path absolute = fs::weakly_canonical(fs::absolute(manifest));
  Plan plan = plan_jobs_from_text(text, manifest.string(), absolute.parent_path());
  plan.manifest = absolute.string();
  return plan;
}

}  // namespace tryon::batch
