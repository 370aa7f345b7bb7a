// tryon verify: exact per-frame proof that a garment does not penetrate a body.
#include "cli_common.h"

#include "tryon/core/errors.h"
#include "tryon/core/exit_codes.h"
#include "tryon/verify/garment_scale.h"
#include "tryon/verify/frame_verifier.h"
#include "tryon/verify/report_io.h"

#include <algorithm>
#include <cctype>
#include <iostream>
#include <map>
#include <memory>

namespace tryon::app {

namespace {
namespace fs = std::filesystem;

struct VerifyCliOptions {
  std::string body, garment, frames, report, junit;
  std::vector<std::string> body_groups, garment_groups;
  PairScaleOptions scale;
  bool contact_ok = false;
  double clearance = 0.0;
  bool per_vertex = false;
  bool no_clearance = false;
  bool continuous = false;
  int max_listed = 200;
};

struct Frame {
  std::string key;
  fs::path body, garment;  // empty: the rest mesh
};

bool is_number(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
}

// Frames in a folder: body_<key>.<ext> and/or garment_<key>.<ext>, paired by
// key and ordered by key (numerically when both keys are numbers). Either
// every key has both files, or every key has the same one of them (the other
// mesh is then the rest mesh): a key with only one file among pairs is a
// mistake (body_1 beside garment_01), refused with the keys it concerns.
std::vector<Frame> frames_in_folder(const fs::path& dir) {
  if (!fs::is_directory(dir)) throw InvalidInput("--frames " + dir.string() + ": not a folder");
  std::map<std::string, Frame> by_key;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    const std::string stem = entry.path().stem().string();
    for (const char* prefix : {"body_", "garment_"}) {
      const std::string p = prefix;
      if (stem.rfind(p, 0) != 0) continue;
      Frame& f = by_key[stem.substr(p.size())];
      f.key = stem.substr(p.size());
      fs::path& slot = p == "body_" ? f.body : f.garment;
      if (!slot.empty())
        throw InvalidInput("--frames " + dir.string() + ": " + slot.filename().string() + " and " +
                           entry.path().filename().string() + " are both " + p + f.key);
      slot = entry.path();
    }
  }
  if (by_key.empty())
    throw InvalidInput("--frames " + dir.string() + ": no files named body_<frame>.<ext> or garment_<frame>.<ext>");
  if (by_key.count("rest"))
    throw InvalidInput("--frames " + dir.string() + ": a frame named 'rest', the name of the rest pose (--body and "
                       "--garment); rename it");
  int paired = 0, body_only = 0, garment_only = 0;
  for (const auto& [key, f] : by_key) {
    paired += !f.body.empty() && !f.garment.empty();
    body_only += f.garment.empty();
    garment_only += f.body.empty();
  }
  if (paired > 0 ? (body_only + garment_only > 0) : (body_only > 0 && garment_only > 0)) {
    std::string lonely;
    int listed = 0;
    for (const auto& [key, f] : by_key)
      if ((f.body.empty() || f.garment.empty()) && listed++ < 5)
        lonely += (lonely.empty() ? "" : ", ") + (f.body.empty() ? f.garment : f.body).filename().string();
    throw InvalidInput("--frames " + dir.string() + ": " + std::to_string(body_only + garment_only) +
                       " frame(s) without their other half (" + lonely + (body_only + garment_only > 5 ? ", ..." : "") +
                       "): name each pair body_<frame> and garment_<frame> with the same <frame>");
  }
  std::map<std::string, std::string> numbers;  // without leading zeros -> as written
  for (const auto& [key, f] : by_key)
    if (is_number(key)) {
      const std::size_t nonzero = key.find_first_not_of('0');
      const auto [it, fresh] = numbers.emplace(nonzero == std::string::npos ? "0" : key.substr(nonzero), key);
      if (!fresh)
        throw InvalidInput("--frames " + dir.string() + ": frames '" + it->second + "' and '" + key +
                           "' are the same number; give each frame one name");
    }
  std::vector<Frame> frames;
  for (auto& [key, f] : by_key) frames.push_back(f);
  std::stable_sort(frames.begin(), frames.end(), [&](const Frame& a, const Frame& b) {
    if (is_number(a.key) && is_number(b.key) && a.key.size() != b.key.size()) return a.key.size() < b.key.size();
    return a.key < b.key;
  });
  return frames;
}

// A frame file must be the rest mesh moved: same vertex count, same faces.
MatrixX3dR frame_vertices(const fs::path& path, const io::MeshReadOptions& read, const TriangleMesh& rest,
                          const std::string& rest_name) {
  const TriangleMesh m = io::read_mesh(path, read);
  if (m.num_vertices() != rest.num_vertices() || m.num_faces() != rest.num_faces())
    throw InvalidInput(path.string() + ": " + std::to_string(m.num_vertices()) + " vertices and " +
                       std::to_string(m.num_faces()) + " faces, but the rest mesh " + rest_name + " has " +
                       std::to_string(rest.num_vertices()) + " and " + std::to_string(rest.num_faces()) +
                       ": a frame must have the rest mesh's topology");
  for (int f = 0; f < m.num_faces(); ++f)
    if (m.F.row(f) != rest.F.row(f))
      throw InvalidInput(path.string() + ": face " + std::to_string(f) + " is (" + std::to_string(m.F(f, 0)) + ", " +
                         std::to_string(m.F(f, 1)) + ", " + std::to_string(m.F(f, 2)) + "), in the rest mesh " +
                         rest_name + " (" + std::to_string(rest.F(f, 0)) + ", " + std::to_string(rest.F(f, 1)) +
                         ", " + std::to_string(rest.F(f, 2)) + "): a frame must have the rest mesh's faces");
  return m.V;
}

void print_frame(const std::string& name, const verify::FrameReport& r) {
  std::cout << name << ": " << verify::to_string(r.status);
  if (r.status == verify::FrameStatus::Undecided) {
    // Nothing was checked: no counts that would read as "none found".
    std::cout << " (" << r.reason << "); not checked\n";
    return;
  }
  std::cout << ", " << r.intersecting_pairs.size() << " intersecting pairs, " << r.inside_vertices.size()
            << " inside vertices";
  if (r.clearance.is_computed) std::cout << ", min clearance " << r.clearance.min * 1000 << " mm";
  std::cout << ", " << r.timings.total_ms << " ms\n";
}

void print_interval(const verify::IntervalRecord& i) {
  const verify::IntervalReport& r = i.report;
  std::cout << "interval " << i.from << " to " << i.to << ": " << verify::to_string(r.status);
  if (!r.reason.empty()) std::cout << " (" << r.reason << ")";
  if (r.contact) {
    const verify::IntervalContact& c = *r.contact;
    std::cout << ", first contact at t in [" << c.t_lo << ", " << c.t_hi << "] of the interval (" << c.kind;
    if (c.garment_vertex >= 0) std::cout << " " << c.garment_vertex << "-" << c.body_face;
    if (c.body_vertex >= 0) std::cout << " " << c.body_vertex << "-" << c.garment_face;
    if (c.garment_edge[0] >= 0)
      std::cout << " (" << c.garment_edge[0] << "," << c.garment_edge[1] << ")-(" << c.body_edge[0] << ","
                << c.body_edge[1] << ")";
    std::cout << ", within " << c.distance_bound << " m)";
  }
  std::cout << ", " << r.timings.total_ms << " ms\n";
}

int run_verify(const VerifyCliOptions& o, const GlobalOptions& global) {
  PathChecks paths;
  paths.input("--body", o.body).input("--garment", o.garment).input_folder("--frames", o.frames);
  // The frames are found and paired before any mesh is read; each frame file
  // is an input, which no report may overwrite.
  const std::vector<Frame> frames = o.frames.empty() ? std::vector<Frame>{} : frames_in_folder(o.frames);
  for (const Frame& f : frames) paths.input("--frames", f.body.string()).input("--frames", f.garment.string());
  paths.output("--report", o.report).output("--junit", o.junit).check();
  if (o.continuous && frames.size() < 2)
    throw InvalidInput("--continuous proves the intervals between consecutive frames: give --frames a folder of at "
                       "least two frames (" + std::to_string(frames.size()) + " given)");
  io::MeshReadOptions read_body, read_garment;
  read_body.groups = o.body_groups;
  read_body.scale = o.scale.body();
  read_garment.groups = o.garment_groups;
  read_garment.scale = o.scale.garment();
  log_info(global, "reading " + o.body + " and " + o.garment);
  const TriangleMesh body = io::read_mesh(o.body, read_body);
  const TriangleMesh garment = io::read_mesh(o.garment, read_garment);
  warn_if_implausible_body_height(body, o.body);
  verify::check_garment_on_body(body.V, garment.V, o.body, o.garment);
  verify::VerifyOptions options;
  options.allow_contact = o.contact_ok;
  options.clearance_threshold = o.clearance;
  options.compute_clearance = !o.no_clearance;
  options.per_vertex_distances = o.per_vertex;
  verify::SequenceVerifier verifier(body, garment, options);
  std::unique_ptr<verify::ContinuousVerifier> continuous;
  if (o.continuous) continuous = std::make_unique<verify::ContinuousVerifier>(body, garment);
  std::vector<verify::IntervalRecord> intervals;
  MatrixX3dR previous_body, previous_garment;

  std::vector<verify::FrameReport> reports;
  verify::ReportContext context;
  context.body = fs::path(o.body).filename().string();
  context.garment = fs::path(o.garment).filename().string();
  context.options = options;
  context.max_listed = o.max_listed;
  // The rest pose is a frame too: a garment that penetrates at rest fails.
  reports.push_back(verifier.verify(body.V, garment.V));
  context.frame_names.push_back("rest");
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const Frame& f = frames[i];
    // A frame file that cannot be read, or is not the rest mesh moved, is bad input for the whole run.
    const MatrixX3dR Vb = f.body.empty() ? body.V : frame_vertices(f.body, read_body, body, o.body);
    const MatrixX3dR Vg = f.garment.empty() ? garment.V : frame_vertices(f.garment, read_garment, garment, o.garment);
    if (const auto problem = verify::garment_placement_problem(Vb, Vg))
      throw InvalidInput("--frames " + o.frames + ", frame " + f.key + ": " + *problem);
    reports.push_back(verifier.verify(Vb, Vg));
    context.frame_names.push_back(f.key);
    // The interval from the previous frame (linear motion of every vertex).
    if (continuous && i > 0)
      intervals.push_back({frames[i - 1].key, f.key,
                           continuous->verify(previous_body, previous_garment, Vb, Vg, reports[reports.size() - 2].status)});
    if (continuous) previous_body = Vb, previous_garment = Vg;
    if (!global.quiet && (i + 1) % 10 == 0)
      log_info(global, "verified " + std::to_string(i + 1) + "/" + std::to_string(frames.size()) + " frames");
  }
  if (!o.report.empty()) verify::write_text_file(o.report, verify::report_to_json(reports, context, intervals));
  if (!o.junit.empty()) verify::write_text_file(o.junit, verify::report_to_junit(reports, context, intervals));

  int clean = 0, violating = 0, undecided = 0;
  for (std::size_t i = 0; i < reports.size(); ++i) {
    const verify::FrameReport& r = reports[i];
    clean += r.status == verify::FrameStatus::Clean;
    violating += r.status == verify::FrameStatus::Penetrating || r.status == verify::FrameStatus::TooClose;
    undecided += r.status == verify::FrameStatus::Undecided;
    if (r.status != verify::FrameStatus::Clean || reports.size() == 1) print_frame(context.frame_names[i], r);
  }
  std::cout << reports.size() << " frames" << (frames.empty() ? "" : " (the rest pose and " + std::to_string(frames.size()) + " from --frames)")
            << ": " << clean << " clean, " << violating << " violating, " << undecided << " undecided\n";
  if (continuous) {
    int interval_clean = 0;
    for (const verify::IntervalRecord& i : intervals) {
      interval_clean += i.report.status == verify::IntervalStatus::Clean;
      violating += i.report.status == verify::IntervalStatus::Penetrating;
      undecided += i.report.status == verify::IntervalStatus::Undecided;
      if (i.report.status != verify::IntervalStatus::Clean) print_interval(i);
    }
    const nlohmann::json sum = verify::interval_summary(intervals);
    std::cout << intervals.size() << " intervals between consecutive frames (continuous-time proof): "
              << interval_clean << " clean, " << sum.at("penetrating").get<int>() << " penetrating, "
              << sum.at("undecided").get<int>() << " undecided\n";
  }
  if (violating > 0) return exit_code::kViolation;
  if (undecided > 0) return exit_code::kUndecided;
  return exit_code::kOk;
}

}  // namespace

Subcommand register_verify(CLI::App& app, const GlobalOptions& global) {
  auto o = std::make_shared<VerifyCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "verify", "Prove with exact predicates that a garment does not penetrate a body, frame by frame "
                "(exit 0 all clean, 3 any penetrating or too close, 5 any undecided, 1 bad input)");
  cmd->add_option("--body", o->body, "Body mesh (closed, outward); the rest pose when --frames is given")->required();
  cmd->add_option("--garment", o->garment, "Garment mesh; the rest pose when --frames is given")->required();
  cmd->add_option("--frames", o->frames,
                  "Folder of frames: body_<frame>.<ext> and/or garment_<frame>.<ext>, the rest meshes' topology; "
                  "the rest pose is verified too");
  cmd->add_option("--group", o->body_groups, "Keep only these OBJ groups of the body (repeatable, or comma-separated)")
      ->delimiter(',');
  cmd->add_option("--garment-group", o->garment_groups, "Keep only these OBJ groups of the garment")->delimiter(',');
  o->scale.add_to(*cmd);
  cmd->add_flag("--contact-ok", o->contact_ok, "Tolerate touching (a garment face resting on a body face)");
  cmd->add_option("--clearance", o->clearance, "Metres: garment vertices closer than this are violations")
      ->check(number_in(0, 1));
  cmd->add_flag("--per-vertex", o->per_vertex, "Write every garment vertex's distance into the JSON report");
  cmd->add_flag("--no-clearance", o->no_clearance, "Skip the clearance statistics (faster)");
  cmd->add_flag("--continuous", o->continuous,
                "Also prove the intervals between consecutive --frames clean, every vertex moving linearly from one "
                "frame to the next (touching counts as a contact there)");
  cmd->add_option("--max-listed", o->max_listed, "List at most this many pairs and inside vertices per frame")
      ->check(number_in(0, 1e9));
  cmd->add_option("--report", o->report, "JSON report (one record per frame)");
  cmd->add_option("--junit", o->junit, "JUnit XML report (one test case per frame)");
  cmd->footer("The garment must be worn on the body in the same units: a garment of another size by a factor of 100 "
              "or placed away from the body is refused (exit 1), never called clean.");
  return {cmd, [o, &global]() { return run_verify(*o, global); }};
}

}  // namespace tryon::app
