#pragma once
// The dressed character in motion, end to end (issue 9):
//   inputs -> (reshape) -> refit the garments -> rig (embed the skeleton,
//   bone-heat weights; cached) -> bind each garment (coat-to-mesh) ->
//   retarget the motion -> per frame: skin the body, deform the garments,
//   verify -> outputs (config.json, report.json, report.html, timings.json,
//   animation.glb, rest.png, strip.png, worst_<k>.png, animation.mp4).
//
// Everything but timings.json (and the timing section of report.json and
// report.html) depends only on the configuration and the input files: run
// again with the written config.json, the other outputs are the same bytes.
#include "tryon/pipeline/pipeline_config.h"
#include "tryon/reshape/feasibility.h"
#include "tryon/verify/frame_verifier.h"

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <array>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace tryon::pipeline {

/// `done` of `total` units of `stage` finished (total 0: a stage without steps).
using ProgressCallback = std::function<void(const std::string& stage, int done, int total)>;

struct GarmentFrameVerdict {
  std::string status;      ///< verify::to_string(FrameStatus)
  int inside_vertices = 0;
  int intersecting_pairs = 0;
  int other_violations = 0;  ///< touching vertices (contact not allowed) and vertices closer than the threshold
  double min_clearance = 0;  ///< metres, approximate; NaN when not computed
  /// The deepest inside vertex's distance to the body surface, metres
  /// (approximate); 0 when no vertex is inside (crossing faces only).
  double max_depth = 0;
  /// Where the worst violation is (final verdicts only; -1 and empty when
  /// clean): the garment vertex (the deepest inside vertex, else a corner of
  /// the first crossing face, else a touching or too-close vertex), its
  /// position (metres) and the body part nearest to it ("left upper arm").
  int violation_vertex = -1;
  Eigen::Vector3d violation_position = Eigen::Vector3d::Zero();
  std::string violation_body_part;
  /// The garment faces at a violation, sorted (final verdicts only).
  std::vector<int> violating_faces;
};

/// What the body self-contact did on one frame (contact/body_contact.h).
struct BodyContactSummary {
  int pairs_before = 0, pairs_after = 0;  ///< exact self-intersecting face pairs of the skinned body
  int contact_vertices = 0, moved_vertices = 0;
  double max_displacement = 0;  ///< metres
  int most_displaced_vertex = -1;
  double volume_change = 0;     ///< relative
  /// Where the garment response left violations, the gaps between parts
  /// near them widened to rig.contact_gap (kept only when the second try of
  /// the response left fewer): vertices pushed, and the largest push, metres.
  int gap_widened_vertices = 0;
  double max_gap_widening = 0;
  /// The largest move of a body vertex from the skinned body, both steps together, metres.
  double max_total_displacement = 0;
  /// The first face pair the body contact left (-1 when proven free), and
  /// the body parts it joins, in words ("left forearm against torso").
  std::array<int, 2> first_pair_left = {-1, -1};
  std::string parts_left;
};

/// What the garment contact response did on one frame (contact/garment_response.h).
struct GarmentResponseSummary {
  int rounds = 0, pushed_vertices = 0, moved_vertices = 0;
  double max_correction = 0, mean_correction = 0, max_correction_change = 0;  ///< metres
  double ease_change_median = 0, ease_change_max = 0;                          ///< metres
  std::string reason;  ///< why the final verdict is not clean
  /// A violation left (garment vertex of the deepest inside vertex, else
  /// a corner of the first crossing face), -1 when clean.
  int violation_vertex = -1;
  /// Garment face pairs crossing each other after the response that did not
  /// before it (exact; contact::GarmentResponseResult::self_intersections_made).
  int self_intersections_made = 0;
  /// The same before the untangling of those crossings (the pushes'), and
  /// the vertices the untangling moved (0 when it did not run or was not
  /// kept).
  int self_intersections_made_by_pushes = 0;
  int untangled_vertices = 0;
  /// "kept", "not kept" (not judged clean with fewer crossings),
  /// "dropped for the motion" (the interval from the previous frame would
  /// penetrate with it, and does not without), or empty (not run).
  std::string untangling;
};

struct FrameVerdict {
  int frame = 0;         ///< output frame index
  int source_frame = 0;  ///< frame of the motion source
  double time_s = 0;     ///< seconds from the first output frame
  /// The final verdict, per garment: of the frame as written (after the
  /// contact response when it is on).
  std::vector<GarmentFrameVerdict> garments;
  bool is_clean = false;  ///< verified, and every garment Clean
  bool is_undecided = false;  ///< a garment Undecided
  /// The raw verdict: the paper's method (skin, deform, verify) with no
  /// contact handling; the same as `garments` when contact is off.
  std::vector<GarmentFrameVerdict> raw_garments;
  bool is_raw_clean = false;
  BodyContactSummary body_contact;
  std::vector<GarmentResponseSummary> responses;  ///< per garment; empty when the response is off
  /// The response ran and the frame is still not clean (see responses' reasons).
  bool is_unresolved = false;
  /// A garment Penetrating or TooClose (the final verdict; the raw one:
  /// has_violation(raw_garments)).
  bool has_violation() const { return has_violation(garments); }
  static bool has_violation(const std::vector<GarmentFrameVerdict>& verdicts) {
    for (const GarmentFrameVerdict& g : verdicts)
      if (g.status == "penetrating" || g.status == "too_close") return true;
    return false;
  }
};

struct AnimationResult {
  nlohmann::json report;   ///< what report.json holds (timings under "timings")
  std::vector<FrameVerdict> frames;
  bool all_clean = false;  ///< the rest pose and every verified frame of every garment Clean
  /// A frame (or the rest pose) of a garment Penetrating or TooClose.
  bool any_violation = false;
  /// A frame (or the rest pose) of a garment Undecided: no proof either way.
  bool any_undecided = false;
  std::vector<std::string> written;  ///< output files, relative to the folder
};

/// The seven parameters report.json shows (`parameters`): the generated
/// mannequin's as configured (and the reshape's), or, for a body read from
/// a file, what the tape measure finds on it when its template is known
/// (the MakeHuman body, the mannequin), else null; never the generator's
/// defaults for a body they did not make. `source` says which. With a
/// refit template (refit.template), `body` is the body file, measured too.
/// `survey_deviation` (reshape::survey_deviation of the body that is worn:
/// the body file, or with a refit template the body refitted to) is added
/// for a measured body file; null otherwise.
nlohmann::json reported_body_parameters(const PipelineConfig& config, const TriangleMesh& template_body,
                                        const TriangleMesh* body = nullptr);

/// How far a body's values are from the survey's adults, as report.json and
/// `tryon refit --report` write it (`beyond_people`: past the line of
/// reshape::kNotAPersonMahalanobis; a distance that is not finite is null).
nlohmann::json survey_deviation_to_json(const reshape::SurveyDeviation& deviation);

/// "<body> does not have a person's shape: <sentence> (the largest of 2,000
/// survey adults is 4.8)": the warning `tryon refit` and `tryon animate` give
/// for a body beyond reshape::kNotAPersonMahalanobis (each adds what follows).
std::string not_a_person_warning(const std::string& body, const std::string& sentence);

/// The files a run always or sometimes writes into its folder under these
/// names (besides worst_<k>.png): an input must not be one of them.
const std::vector<std::string>& output_file_names();

/// Every verdict as the verifier gave it: `source_frame` -1 for the rest pose,
/// `garment` the index in the configuration's garment list.
using FrameObserver = std::function<void(int source_frame, std::size_t garment, const verify::FrameReport& report)>;

/// One picture of a violation, see AnimateOptions::violation_pictures.
struct ViolationPictureRequest {
  int source_frame = -1;  ///< frame of the motion source; -1 for the rest pose
  Eigen::Vector3d focus = Eigen::Vector3d::Zero();  ///< the violation, metres
  double depth = 0;       ///< how far inside the body it lies (0 for an intersecting pair)
  std::string file;       ///< PNG file name in the output folder
};

struct AnimateOptions {
  /// Called for the rest pose and every verified frame, in order (the batch
  /// engine builds its job results from these).
  FrameObserver observer;
  /// Folder for the rig cache (skeleton and weights keyed by the body's
  /// fingerprint); empty: <out>/cache.
  std::filesystem::path cache_dir;
  /// Folder where the generated mannequin and garment templates are kept
  /// between processes (body::MannequinOptions::template_cache; the batch
  /// engine's RUN_DIR/cache/templates); empty: built in this process.
  std::filesystem::path template_cache;
  /// Where the embedded demo's motion is looked for (01_03.bvh).
  std::filesystem::path demo_bvh = "/usr/share/assimp/models/BVH/01_03.bvh";
  /// Close-up pictures of chosen violations (the batch report's worst
  /// cases): when set, called once every frame is verified (after the
  /// observer's last call); each returned request is drawn with
  /// violation_picture (violation_picture.h) at its frame and written to
  /// `file` in the output folder (listed in AnimationResult::written). A
  /// request for a frame that was not verified is an error. Independent of
  /// output.pictures.
  std::function<std::vector<ViolationPictureRequest>()> violation_pictures;
  /// Problems found before the frame loop (a body intersecting itself at
  /// rest, a garment not clean at rest after the refit), in words naming
  /// the elements: the command line prints them as warnings at once.
  std::function<void(const std::string&)> warn;
};

/// Runs the pipeline and writes its outputs into `out_dir` (created). Each file
/// is written atomically. Throws InvalidInput / IoError / TopologyError /
/// SolverError for bad input, naming the file or the element; the outputs
/// already written stay (each one is complete).
AnimationResult run_animation(const PipelineConfig& config, const std::filesystem::path& out_dir,
                              const ProgressCallback& progress = {}, const AnimateOptions& options = {});

/// The embedded demo's configuration: the generated mannequin reshaped to a
/// non-default parameter set, its generated suit refitted, the CMU climbing
/// motion `bvh` when that file exists (else the generated walk). `quick`
/// shrinks it for tests: a 4,000-face body, a 2,000-face shirt, 2 s of motion
/// at 10 fps, small pictures, no video.
PipelineConfig demo_config(const std::filesystem::path& bvh, bool quick);

}  // namespace tryon::pipeline
