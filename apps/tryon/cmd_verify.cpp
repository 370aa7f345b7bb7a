// tryon verify: exact per-frame proof that a garment does not penetrate a body.
#include "cli_common.h"

#include "tryon/core/errors.h"
#include "tryon/verify/frame_verifier.h"
#include "tryon/verify/report_io.h"

#include <algorithm>
#include <iostream>
#include <map>
#include <memory>

namespace tryon::app {

namespace {
namespace fs = std::filesystem;

struct VerifyCliOptions {
  std::string body, garment, frames, report, junit;
  MeshInputOptions input;            // --group selects body groups; --scale applies to both
  std::vector<std::string> garment_groups;
  bool contact_ok = false;
  double clearance = 0.0;
  bool per_vertex = false;
  bool no_clearance = false;
  int max_listed = 200;
};

struct Frame {
  std::string key;
  fs::path body, garment;  // empty: the rest mesh
};

// Frames in a folder: body_<key>.<ext> and/or garment_<key>.<ext>, paired by
// key and ordered by key (numerically when both keys are numbers).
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
      (p == "body_" ? f.body : f.garment) = entry.path();
    }
  }
  if (by_key.empty())
    throw InvalidInput("--frames " + dir.string() + ": no files named body_<frame>.<ext> or garment_<frame>.<ext>");
  std::vector<Frame> frames;
  for (auto& [key, f] : by_key) frames.push_back(f);
  auto is_number = [](const std::string& s) {
    return !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
  };
  std::stable_sort(frames.begin(), frames.end(), [&](const Frame& a, const Frame& b) {
    if (is_number(a.key) && is_number(b.key) && a.key.size() != b.key.size()) return a.key.size() < b.key.size();
    return a.key < b.key;
  });
  return frames;
}

int run_verify(const VerifyCliOptions& o, const GlobalOptions& global) {
  const io::MeshReadOptions read = o.input.read_options();
  io::MeshReadOptions read_garment = read;
  read_garment.groups = o.garment_groups;
  log_info(global, "reading " + o.body + " and " + o.garment);
  const TriangleMesh body = io::read_mesh(o.body, read);
  const TriangleMesh garment = io::read_mesh(o.garment, read_garment);
  verify::VerifyOptions options;
  options.allow_contact = o.contact_ok;
  options.clearance_threshold = o.clearance;
  options.compute_clearance = !o.no_clearance;
  options.per_vertex_distances = o.per_vertex;
  verify::SequenceVerifier verifier(body, garment, options);

  std::vector<verify::FrameReport> reports;
  verify::ReportContext context;
  context.body = fs::path(o.body).filename().string();
  context.garment = fs::path(o.garment).filename().string();
  context.options = options;
  context.max_listed = o.max_listed;
  if (o.frames.empty()) {
    reports.push_back(verifier.verify(body.V, garment.V));
    context.frame_names.push_back("rest");
  } else {
    const std::vector<Frame> frames = frames_in_folder(o.frames);
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const Frame& f = frames[i];
      // A frame file that cannot be read is bad input for the whole run.
      const MatrixX3dR Vb = f.body.empty() ? body.V : io::read_mesh(f.body, read).V;
      const MatrixX3dR Vg = f.garment.empty() ? garment.V : io::read_mesh(f.garment, read_garment).V;
      reports.push_back(verifier.verify(Vb, Vg));
      context.frame_names.push_back(f.key);
      if (!global.quiet && (i + 1) % 10 == 0) log_info(global, "verified " + std::to_string(i + 1) + "/" + std::to_string(frames.size()) + " frames");
    }
  }
  if (!o.report.empty()) verify::write_text_file(o.report, verify::report_to_json(reports, context));
  if (!o.junit.empty()) verify::write_text_file(o.junit, verify::report_to_junit(reports, context));

  int clean = 0, penetrating = 0, undecided = 0;
  for (std::size_t i = 0; i < reports.size(); ++i) {
    const verify::FrameReport& r = reports[i];
    clean += r.status == verify::FrameStatus::Clean;
    penetrating += r.status == verify::FrameStatus::Penetrating || r.status == verify::FrameStatus::TooClose;
    undecided += r.status == verify::FrameStatus::Undecided;
    if (r.status != verify::FrameStatus::Clean || reports.size() == 1) {
      std::cout << context.frame_names[i] << ": " << verify::to_string(r.status);
      if (!r.reason.empty()) std::cout << " (" << r.reason << ")";
      std::cout << ", " << r.intersecting_pairs.size() << " intersecting pairs, " << r.inside_vertices.size()
                << " inside vertices";
      if (r.clearance.is_computed) std::cout << ", min clearance " << r.clearance.min * 1000 << " mm";
      std::cout << ", " << r.timings.total_ms << " ms\n";
    }
  }
  std::cout << reports.size() << " frames: " << clean << " clean, " << penetrating << " violating, " << undecided
            << " undecided\n";
  if (penetrating > 0) return 3;
  if (undecided > 0) return 1;  // undecided always comes from unusable input (open body, NaN, counts)
  return 0;
}

}  // namespace

Subcommand register_verify(CLI::App& app, const GlobalOptions& global) {
  auto o = std::make_shared<VerifyCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "verify", "Prove with exact predicates that a garment does not penetrate a body, frame by frame "
                "(exit 0 all clean, 3 any penetrating or too close, 1 bad input or undecided)");
  cmd->add_option("--body", o->body, "Body mesh (closed, outward); the rest pose when --frames is given")->required();
  cmd->add_option("--garment", o->garment, "Garment mesh; the rest pose when --frames is given")->required();
  cmd->add_option("--frames", o->frames,
                  "Folder of frames: body_<frame>.<ext> and/or garment_<frame>.<ext>, same topology as the rest meshes");
  o->input.add_to(*cmd);
  cmd->add_option("--garment-group", o->garment_groups, "Keep only these OBJ groups of the garment (--group is the body's)")
      ->delimiter(',');
  cmd->add_flag("--contact-ok", o->contact_ok, "Tolerate touching (a garment face resting on a body face)");
  cmd->add_option("--clearance", o->clearance, "Metres: garment vertices closer than this are violations")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--per-vertex", o->per_vertex, "Write every garment vertex's distance into the JSON report");
  cmd->add_flag("--no-clearance", o->no_clearance, "Skip the clearance statistics (faster)");
  cmd->add_option("--max-listed", o->max_listed, "List at most this many pairs and inside vertices per frame")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--report", o->report, "JSON report (one record per frame)");
  cmd->add_option("--junit", o->junit, "JUnit XML report (one test case per frame)");
  return {cmd, [o, &global]() { return run_verify(*o, global); }};
}

}  // namespace tryon::app
