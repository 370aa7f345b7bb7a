#include "tryon/batch/job.h"

#include "verdict_members_json.h"

#include "tryon/core/checksum.h"
#include "tryon/core/errors.h"
#include "tryon/core/json_file.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <limits>
#include <type_traits>

namespace tryon::batch {

namespace {
using ojson = nlohmann::ordered_json;
using json = nlohmann::json;

const char* kind_name(BodySource::Kind k) { return k == BodySource::Kind::File ? "file" : "parameters"; }
const char* kind_name(GarmentItem::Kind k) { return k == GarmentItem::Kind::File ? "file" : "generated"; }

ojson parameters_to_json(const body::BodyParameters& p) {
  ojson j;
  for (const body::BodyParameterField& f : body::body_parameter_fields()) j[f.name] = p.*f.member;
  return j;
}

// `with_paths`: the run-folder form keeps absolute paths; the identity form
// keeps only the checksums, so moving an input file keeps the job id.
ojson spec_json(const JobSpec& s, bool with_paths) {
  ojson j;
  if (with_paths) {
    j["format"] = "tryon-batch-job";
    j["version"] = 1;
    j["id"] = s.id;
  }
  ojson b;
  b["id"] = s.body.id;
  b["kind"] = kind_name(s.body.kind);
  b["origin"] = s.body.origin;
  if (s.body.kind == BodySource::Kind::File) {
    if (with_paths) b["file"] = s.body.file;
    b["sha256"] = s.body.file_sha256;
    b["scale"] = s.body.scale;
    b["groups"] = s.body.groups;
  } else {
    b["template"] = s.body.template_name;
    b["parameters"] = parameters_to_json(s.body.parameters);
    b["seed"] = s.body.seed;
    b["faces"] = s.body.faces;
  }
  j["body"] = b;
  ojson g;
  g["id"] = s.garments.id;
  ojson items = ojson::array();
  for (const GarmentItem& it : s.garments.items) {
    ojson i;
    i["name"] = it.name;
    i["kind"] = kind_name(it.kind);
    if (it.kind == GarmentItem::Kind::File) {
      if (with_paths) i["file"] = it.file;
      i["sha256"] = it.file_sha256;
      i["scale"] = it.scale;
      i["groups"] = it.groups;
    } else {
      i["type"] = body::to_string(it.type);
      i["ease"] = it.ease;
      i["faces"] = it.faces;
    }
    items.push_back(i);
  }
  g["items"] = items;
  j["garments"] = g;
  ojson m;
  m["id"] = s.motion.id;
  if (with_paths) m["file"] = s.motion.file;
  m["sha256"] = s.motion.file_sha256;
  m["first"] = s.motion.first;
  m["last"] = s.motion.last;
  m["step"] = s.motion.step;
  m["file_frames"] = s.motion.file_frames;
  j["motion"] = m;
  j["pipeline"] = ojson::parse(s.pipeline_json);
  return j;
}

// Reading: every access names the file and the member on failure.
struct Reader {
  const std::string& name;
  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw InvalidInput(name + ": " + where + ": " + what);
  }
  const json& at(const json& j, const std::string& key, const std::string& where) const {
    if (!j.is_object() || !j.contains(key)) fail(where, "missing member \"" + key + "\"");
    return j.at(key);
  }
  template <class T>
  T get(const json& j, const std::string& key, const std::string& where) const {
    const json& v = at(j, key, where);
    try {
      // An integer field holding 1e200 would be an undefined conversion.
      if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool> && sizeof(T) < sizeof(long long))
        return static_cast<T>(json_integer(v, where + "/" + key, std::numeric_limits<T>::min(),
                                           std::numeric_limits<T>::max()));
      else if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>)
        if (!v.is_number_integer()) fail(where + "/" + key, "must be an integer");
      return v.get<T>();
    } catch (const json::exception& e) {
      fail(where + "/" + key, std::string("wrong type: ") + e.what());
    }
  }
};

body::BodyParameters parameters_from_json(const Reader& r, const json& j, const std::string& where) {
  body::BodyParameters p;
  for (const body::BodyParameterField& f : body::body_parameter_fields()) p.*f.member = r.get<double>(j, f.name, where);
  return p;
}

// A result's checksum: SHA-256 of the compact dump of its members before
// "checksum", in their order (the writer's and the reader's one canonical form).
std::string checksum_of_members(const ojson& result_without_checksum) { return sha256_hex(result_without_checksum.dump()); }

ojson verdict_to_json(const FrameVerdict& v) {
  ojson j;
  j["frame"] = v.frame;
  j["garment"] = v.garment;
  j["status"] = verify::to_string(v.status);
  j["reason"] = v.reason;
  j["intersecting_pairs"] = v.intersecting_pairs;
  j["inside_vertices"] = v.inside_vertices;
  j["too_close_vertices"] = v.too_close_vertices;
  j["max_depth"] = v.max_depth;
  if (v.has_clearance)
    j["clearance"] = {{"min", v.min_clearance}, {"p01", v.p01_clearance}, {"mean", v.mean_clearance}};
  else
    j["clearance"] = nullptr;
  return j;
}

verify::FrameStatus parse_frame_status(const Reader& r, const std::string& s, const std::string& where) {
  for (verify::FrameStatus f : {verify::FrameStatus::Clean, verify::FrameStatus::Penetrating,
                                verify::FrameStatus::TooClose, verify::FrameStatus::Undecided})
    if (s == verify::to_string(f)) return f;
  r.fail(where, "unknown frame status \"" + s + "\"");
}

}  // namespace

std::vector<int> MotionSource::frames() const {
  std::vector<int> out;
  for (int f = first; f <= last && step > 0; f += step) out.push_back(f);
  return out;
}

const char* to_string(JobStatus s) {
  switch (s) {
    case JobStatus::Clean: return "clean";
    case JobStatus::Penetrating: return "penetrating";
    case JobStatus::TooClose: return "too_close";
    case JobStatus::Undecided: return "undecided";
    case JobStatus::Failed: return "failed";
  }
  return "?";
}

JobStatus parse_job_status(const std::string& s) {
  for (JobStatus j : {JobStatus::Clean, JobStatus::Penetrating, JobStatus::TooClose, JobStatus::Undecided,
                      JobStatus::Failed})
    if (s == to_string(j)) return j;
  throw InvalidInput("unknown job status \"" + s + "\" (expected clean, penetrating, too_close, undecided or failed)");
}

JobStatus status_of_verdicts(const std::vector<FrameVerdict>& verdicts) {
  bool too_close = false, undecided = false;
  for (const FrameVerdict& v : verdicts) {
    if (v.status == verify::FrameStatus::Penetrating) return JobStatus::Penetrating;
    too_close |= v.status == verify::FrameStatus::TooClose;
    undecided |= v.status == verify::FrameStatus::Undecided;
  }
  if (too_close) return JobStatus::TooClose;
  if (undecided) return JobStatus::Undecided;
  return JobStatus::Clean;
}

JobStatus status_of_verdicts_and_intervals(const JobResult& r) {
  JobStatus s = status_of_verdicts(r.verdicts);
  // The motion between frames: a penetrating interval is a penetration.
  if (r.intervals && r.intervals->penetrating > 0) s = JobStatus::Penetrating;
  else if (r.intervals && r.intervals->undecided > 0 && s == JobStatus::Clean) s = JobStatus::Undecided;
  return s;
}

std::string job_spec_sha256(const JobSpec& spec) { return sha256_hex(job_identity_text(spec)); }

std::string job_id_of(const JobSpec& spec) { return job_spec_sha256(spec).substr(0, 16); }

std::vector<std::string> result_inconsistencies(const JobSpec& spec, const JobResult& r) {
  std::vector<std::string> out;
  if (r.job_id != spec.id) out.push_back("it is the result of job " + r.job_id + ", not of " + spec.id);
  if (r.job_spec_sha256 != job_spec_sha256(spec))
    out.push_back("it was run from another job spec (job_spec_sha256 " +
                  (r.job_spec_sha256.empty() ? std::string("missing") : r.job_spec_sha256) + ")");
  if (r.status == JobStatus::Failed) {
    if (r.error.empty()) out.push_back("it is failed without an error");
    return out;
  }
  if (!r.error.empty()) out.push_back("it is " + std::string(to_string(r.status)) + " with an error");
  const JobStatus implied = status_of_verdicts_and_intervals(r);
  if (r.status != implied)
    out.push_back(std::string("its status is ") + to_string(r.status) + " but its verdicts and intervals say " +
                  to_string(implied));
  if (r.motion_frames != spec.motion.frames())
    out.push_back("its " + std::to_string(r.motion_frames.size()) + " frames are not the job's " +
                  std::to_string(spec.motion.frames().size()) + " selected frames");
  for (std::size_t k = 0; k < r.verdicts.size(); ++k) {
    const FrameVerdict& v = r.verdicts[k];
    const std::string which = "verdict " + std::to_string(k);
    if (v.status == verify::FrameStatus::Clean && v.intersecting_pairs + v.inside_vertices + v.too_close_vertices > 0)
      out.push_back(which + " is clean with violations");
    if (v.frame != -1 && std::find(r.motion_frames.begin(), r.motion_frames.end(), v.frame) == r.motion_frames.end())
      out.push_back(which + " is of frame " + std::to_string(v.frame) + ", not selected");
    const auto& items = spec.garments.items;
    if (std::none_of(items.begin(), items.end(), [&](const GarmentItem& g) { return g.name == v.garment; }))
      out.push_back(which + " is of garment \"" + v.garment + "\", not in the job");
  }
  for (const GarmentItem& g : spec.garments.items)
    if (std::none_of(r.verdicts.begin(), r.verdicts.end(), [&](const FrameVerdict& v) { return v.garment == g.name; }))
      out.push_back("it has no verdict for garment \"" + g.name + "\"");
  if (r.intervals && r.intervals->clean + r.intervals->penetrating + r.intervals->undecided != r.intervals->checked)
    out.push_back("its interval counts do not add up to the intervals checked");
  return out;
}

std::string job_spec_to_json(const JobSpec& spec) { return spec_json(spec, true).dump(2) + "\n"; }

std::string job_identity_text(const JobSpec& spec) { return spec_json(spec, false).dump(); }

JobSpec job_spec_from_json(const std::string& text, const std::string& name) {
  const Reader r{name};
  const json j = parse_json_text(text, name);
  if (r.get<std::string>(j, "format", "") != "tryon-batch-job") r.fail("/format", "expected \"tryon-batch-job\"");
  JobSpec s;
  s.id = r.get<std::string>(j, "id", "");
  const json& b = r.at(j, "body", "");
  s.body.id = r.get<std::string>(b, "id", "/body");
  s.body.origin = r.get<std::string>(b, "origin", "/body");
  const std::string bkind = r.get<std::string>(b, "kind", "/body");
  if (bkind == "file") {
    s.body.kind = BodySource::Kind::File;
    s.body.file = r.get<std::string>(b, "file", "/body");
    s.body.file_sha256 = r.get<std::string>(b, "sha256", "/body");
    s.body.scale = r.get<double>(b, "scale", "/body");
    s.body.groups = r.get<std::vector<std::string>>(b, "groups", "/body");
  } else if (bkind == "parameters") {
    s.body.kind = BodySource::Kind::Parameters;
    s.body.template_name = r.get<std::string>(b, "template", "/body");
    s.body.parameters = parameters_from_json(r, r.at(b, "parameters", "/body"), "/body/parameters");
    s.body.seed = r.get<std::uint64_t>(b, "seed", "/body");
    s.body.faces = r.get<int>(b, "faces", "/body");
  } else {
    r.fail("/body/kind", "expected \"file\" or \"parameters\"");
  }
  const json& g = r.at(j, "garments", "");
  s.garments.id = r.get<std::string>(g, "id", "/garments");
  const json& items = r.at(g, "items", "/garments");
  for (std::size_t k = 0; k < items.size(); ++k) {
    const std::string where = "/garments/items/" + std::to_string(k);
    const json& i = items[k];
    GarmentItem it;
    it.name = r.get<std::string>(i, "name", where);
    const std::string kind = r.get<std::string>(i, "kind", where);
    if (kind == "file") {
      it.kind = GarmentItem::Kind::File;
      it.file = r.get<std::string>(i, "file", where);
      it.file_sha256 = r.get<std::string>(i, "sha256", where);
      it.scale = r.get<double>(i, "scale", where);
      it.groups = r.get<std::vector<std::string>>(i, "groups", where);
    } else if (kind == "generated") {
      it.kind = GarmentItem::Kind::Generated;
      it.type = body::parse_garment_type(r.get<std::string>(i, "type", where));
      it.ease = r.get<double>(i, "ease", where);
      it.faces = r.get<int>(i, "faces", where);
    } else {
      r.fail(where + "/kind", "expected \"file\" or \"generated\"");
    }
    s.garments.items.push_back(it);
  }
  const json& m = r.at(j, "motion", "");
  s.motion.id = r.get<std::string>(m, "id", "/motion");
  s.motion.file = r.get<std::string>(m, "file", "/motion");
  s.motion.file_sha256 = r.get<std::string>(m, "sha256", "/motion");
  s.motion.first = r.get<int>(m, "first", "/motion");
  s.motion.last = r.get<int>(m, "last", "/motion");
  s.motion.step = r.get<int>(m, "step", "/motion");
  s.motion.file_frames = r.get<int>(m, "file_frames", "/motion");
  s.pipeline_json = r.at(j, "pipeline", "").dump();
  return s;
}

std::string job_result_to_json(const JobResult& res) {
  ojson j;
  j["format"] = "tryon-batch-result";
  j["version"] = 1;
  j["job"] = res.job_id;
  j["job_spec_sha256"] = res.job_spec_sha256;
  j["executor"] = res.executor;
  j["status"] = to_string(res.status);
  j["error"] = res.error;
  j["animated"] = res.is_animated;
  j["motion"] = {{"file_frames", res.motion_file_frames}, {"frames", res.motion_frames}};
  ojson verdicts = ojson::array();
  for (const FrameVerdict& v : res.verdicts) verdicts.push_back(verdict_to_json(v));
  j["verdicts"] = verdicts;
  ojson worst = ojson::array();
  for (const Violation& v : res.worst) {
    ojson w;
    w["frame"] = v.frame;
    w["garment"] = v.garment;
    w["kind"] = v.kind;
    w["element"] = v.element;
    w["body_face"] = v.body_face;
    w["position"] = {v.x, v.y, v.z};
    w["depth"] = v.depth;
    worst.push_back(w);
  }
  j["worst"] = worst;
  if (res.has_clearance)
    j["clearance"] = {{"min", res.min_clearance}, {"p01", res.p01_clearance}, {"mean", res.mean_clearance}};
  else
    j["clearance"] = nullptr;
  ojson fit = ojson::object();
  for (const auto& [k, v] : res.fit) fit[k] = v;
  j["fit"] = fit;
  j["notes"] = res.notes;
  ojson pictures = ojson::array();
  for (const JobPicture& p : res.pictures)
    pictures.push_back({{"file", p.file}, {"caption", p.caption}, {"sha256", p.sha256}});
  j["pictures"] = pictures;
  j["raw"] = internal::raw_verdicts_to_json(res);
  j["intervals"] = internal::interval_counts_to_json(res);
  j["checksum"] = checksum_of_members(j);
  return j.dump(2) + "\n";
}

std::string result_checksum_problem(const std::string& text, const std::string& name) {
  ojson j;
  try {
    j = ojson::parse(text);
  } catch (const ojson::exception&) {
    return name + ": not valid JSON";
  }
  if (!j.is_object() || !j.contains("checksum") || !j.at("checksum").is_string())
    return name + ": no checksum (written by an older tryon, or not by tryon)";
  const std::string stored = j.at("checksum").get<std::string>();
  j.erase("checksum");
  if (checksum_of_members(j) != stored) return name + ": its checksum does not match its content (changed after it was written)";
  return "";
}

JobResult job_result_from_json(const std::string& text, const std::string& name) {
  const Reader r{name};
  const json j = parse_json_text(text, name);
  if (r.get<std::string>(j, "format", "") != "tryon-batch-result") r.fail("/format", "expected \"tryon-batch-result\"");
  JobResult res;
  res.job_id = r.get<std::string>(j, "job", "");
  // Results written before checksums have no job_spec_sha256 (they do not check).
  if (j.contains("job_spec_sha256")) res.job_spec_sha256 = r.get<std::string>(j, "job_spec_sha256", "");
  res.executor = r.get<std::string>(j, "executor", "");
  try {
    res.status = parse_job_status(r.get<std::string>(j, "status", ""));
  } catch (const InvalidInput& e) {
    r.fail("/status", e.what());
  }
  res.error = r.get<std::string>(j, "error", "");
  res.is_animated = r.get<bool>(j, "animated", "");
  const json& m = r.at(j, "motion", "");
  res.motion_file_frames = r.get<int>(m, "file_frames", "/motion");
  res.motion_frames = r.get<std::vector<int>>(m, "frames", "/motion");
  const json& verdicts = r.at(j, "verdicts", "");
  for (std::size_t k = 0; k < verdicts.size(); ++k) {
    const std::string where = "/verdicts/" + std::to_string(k);
    const json& v = verdicts[k];
    FrameVerdict f;
    f.frame = r.get<int>(v, "frame", where);
    f.garment = r.get<std::string>(v, "garment", where);
    f.status = parse_frame_status(r, r.get<std::string>(v, "status", where), where + "/status");
    f.reason = r.get<std::string>(v, "reason", where);
    f.intersecting_pairs = r.get<int>(v, "intersecting_pairs", where);
    f.inside_vertices = r.get<int>(v, "inside_vertices", where);
    f.too_close_vertices = r.get<int>(v, "too_close_vertices", where);
    f.max_depth = r.get<double>(v, "max_depth", where);
    const json& c = r.at(v, "clearance", where);
    f.has_clearance = !c.is_null();
    if (f.has_clearance) {
      f.min_clearance = r.get<double>(c, "min", where + "/clearance");
      f.p01_clearance = r.get<double>(c, "p01", where + "/clearance");
      f.mean_clearance = r.get<double>(c, "mean", where + "/clearance");
    }
    res.verdicts.push_back(f);
  }
  const json& worst = r.at(j, "worst", "");
  for (std::size_t k = 0; k < worst.size(); ++k) {
    const std::string where = "/worst/" + std::to_string(k);
    const json& w = worst[k];
    Violation v;
    v.frame = r.get<int>(w, "frame", where);
    v.garment = r.get<std::string>(w, "garment", where);
    v.kind = r.get<std::string>(w, "kind", where);
    v.element = r.get<int>(w, "element", where);
    v.body_face = r.get<int>(w, "body_face", where);
    const auto p = r.get<std::vector<double>>(w, "position", where);
    if (p.size() != 3) r.fail(where + "/position", "expected 3 numbers");
    v.x = p[0], v.y = p[1], v.z = p[2];
    v.depth = r.get<double>(w, "depth", where);
    res.worst.push_back(v);
  }
  const json& c = r.at(j, "clearance", "");
  res.has_clearance = !c.is_null();
  if (res.has_clearance) {
    res.min_clearance = r.get<double>(c, "min", "/clearance");
    res.p01_clearance = r.get<double>(c, "p01", "/clearance");
    res.mean_clearance = r.get<double>(c, "mean", "/clearance");
  }
  // ordered_json keeps the fit report's insertion order on the way back.
  r.at(j, "fit", "");
  const ojson fit = ojson::parse(text).at("fit");
  for (const auto& [k, v] : fit.items()) res.fit.emplace_back(k, v.get<double>());
  res.notes = r.get<std::vector<std::string>>(j, "notes", "");
  // Results written before the contact response existed have no "raw".
  if (j.contains("raw") && !j.at("raw").is_null()) {
    const json& raw = j.at("raw");
    JobResult::RawVerdicts rv;
    rv.frames_clean = r.get<int>(raw, "frames_clean", "/raw");
    rv.frames_penetrating = r.get<int>(raw, "frames_penetrating", "/raw");
    rv.frames_undecided = r.get<int>(raw, "frames_undecided", "/raw");
    rv.frames_unresolved = r.get<int>(raw, "frames_unresolved", "/raw");
    res.raw = rv;
  }
  // Results written before the continuous-time proof existed have no "intervals".
  if (j.contains("intervals") && !j.at("intervals").is_null()) {
    const json& in = j.at("intervals");
    JobResult::IntervalCounts c;
    c.checked = r.get<int>(in, "checked", "/intervals");
    c.clean = r.get<int>(in, "clean", "/intervals");
    c.penetrating = r.get<int>(in, "penetrating", "/intervals");
    c.undecided = r.get<int>(in, "undecided", "/intervals");
    c.unchecked = r.get<int>(in, "unchecked", "/intervals");
    res.intervals = c;
  }
  // Results written before pictures existed have no "pictures" member.
  if (j.contains("pictures")) {
    const json& pictures = j.at("pictures");
    if (!pictures.is_array()) r.fail("/pictures", "expected an array");
    for (std::size_t k = 0; k < pictures.size(); ++k) {
      const std::string where = "/pictures/" + std::to_string(k);
      JobPicture p;
      p.file = r.get<std::string>(pictures[k], "file", where);
      p.caption = r.get<std::string>(pictures[k], "caption", where);
      p.sha256 = r.get<std::string>(pictures[k], "sha256", where);
      if (p.file.rfind("pictures/", 0) != 0 || p.file.find("..") != std::string::npos)
        r.fail(where + "/file", "expected a file under pictures/");
      res.pictures.push_back(p);
    }
  }
  return res;
}

std::string job_timings_to_json(const std::string& job_id, const JobTimings& t) {
  ojson j;
  j["format"] = "tryon-batch-timings";
  j["job"] = job_id;
  j["threads"] = t.threads;
  j["total_ms"] = t.total_ms;
  ojson stages = ojson::object();
  for (const auto& [k, v] : t.stages_ms) stages[k] = v;
  j["stages_ms"] = stages;
  return j.dump(2) + "\n";
}

}  // namespace tryon::batch
