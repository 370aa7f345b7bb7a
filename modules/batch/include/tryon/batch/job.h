#pragma once
// One batch job: a (body, garment set, motion) triple with the pipeline
// configuration, and what running it found. The engine (runner.h) only moves
// these around; what a job does is the executor's business, so the animate
// pipeline (issue 9) plugs in as one JobExecutor.
//
// Results compare byte for byte between runs: a JobResult holds only what
// the inputs determine; wall-clock times go to JobTimings, kept in a separate
// file (docs/batch.md, "Run folder").
#include "tryon/body/garment.h"
#include "tryon/body/mannequin.h"
#include "tryon/verify/frame_verifier.h"

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace tryon::batch {

/// Where a body comes from: a mesh file, or the generated mannequin with these
/// parameters (a parameter set of the manifest, or one point of a grid or a
/// random sample over the parameter space).
struct BodySource {
  enum class Kind { File, Parameters };
  std::string id;  ///< unique among the plan's bodies (grid/sample points get "<id>-<index>")
  Kind kind = Kind::Parameters;
  // Kind::File
  std::string file;            ///< absolute path
  std::string file_sha256;     ///< content checksum at plan time (hex)
  double scale = 1.0;          ///< coordinates multiplied by this on load
  std::vector<std::string> groups;  ///< OBJ groups kept (empty: all)
  // Kind::Parameters
  std::string template_name = "mannequin";  ///< the template reshaped (only the generated mannequin in this branch)
  body::BodyParameters parameters;          ///< metres
  std::uint64_t seed = 0;                   ///< secondary shape (MannequinOptions::seed)
  int faces = 12894;                        ///< MannequinOptions::target_faces
  std::string origin = "parameters";        ///< "file", "parameters", "grid" or "random"
};

/// One garment of a set: a mesh file, or a generated garment fitted to a generated body.
struct GarmentItem {
  enum class Kind { File, Generated };
  std::string name;  ///< label in reports ("shirt", or the file stem)
  Kind kind = Kind::Generated;
  std::string file, file_sha256;
  double scale = 1.0;
  std::vector<std::string> groups;
  body::GarmentType type = body::GarmentType::Shirt;
  double ease = 0.015;  ///< metres
  int faces = 0;        ///< 0: body::default_garment_faces
};

/// The garments worn together in one job.
struct GarmentSet {
  std::string id;
  std::vector<GarmentItem> items;  ///< at least one
};

/// A motion file and the frames of it to run: first, first + step, ... <= last.
struct MotionSource {
  std::string id;
  std::string file, file_sha256;
  int first = 0;
  int last = 0;  ///< inclusive; the plan resolves "to the end" to the last frame
  int step = 1;  ///< subsampling, >= 1
  int file_frames = 0;  ///< frames in the file at plan time
  /// The source frame indices selected, in order.
  std::vector<int> frames() const;
};

/// Everything a job needs; written to the run folder by `plan`.
struct JobSpec {
  std::string id;  ///< stable: hex digest of the canonical JSON of everything below (checksums, not paths)
  BodySource body;
  GarmentSet garments;
  MotionSource motion;
  /// The manifest's "pipeline" object, canonical JSON text (sorted keys);
  /// "{}" when absent. Its "verify" member holds the verifier options.
  std::string pipeline_json = "{}";
};

enum class JobStatus {
  Clean,        ///< every verified frame of every garment Clean
  Penetrating,  ///< some frame penetrating
  TooClose,     ///< no penetration, some frame closer than the clearance threshold
  Undecided,    ///< no violation found, but some frame could not be decided
  Failed,       ///< the job did not run to the end: see JobResult::error
};
const char* to_string(JobStatus s);
/// Inverse of to_string; throws InvalidInput.
JobStatus parse_job_status(const std::string& s);

/// The verdict of one frame for one garment of the set.
struct FrameVerdict {
  int frame = -1;  ///< source frame index in the motion file; -1 for the rest (bind) pose
  std::string garment;  ///< GarmentItem::name
  verify::FrameStatus status = verify::FrameStatus::Undecided;
  std::string reason;
  int intersecting_pairs = 0, inside_vertices = 0, too_close_vertices = 0;
  double max_depth = 0;  ///< deepest inside vertex, metres (0 if none)
  bool has_clearance = false;
  double min_clearance = 0, p01_clearance = 0, mean_clearance = 0;  ///< metres, approximate
};

/// One of the worst violations of a job.
struct Violation {
  int frame = -1;
  std::string garment;
  std::string kind;  ///< "inside_vertex" or "intersecting_pair"
  int element = -1;  ///< garment vertex, or garment face of the pair
  int body_face = -1;  ///< for a pair
  double x = 0, y = 0, z = 0;  ///< metres
  double depth = 0;  ///< inside vertices: distance to the body surface
};

/// A picture of a result (the worst case), written by the engine into the
/// run folder before the result (so a result's pictures are complete too).
struct JobPicture {
  std::string file;     ///< relative to the run folder: "pictures/<job id>.png"
  std::string caption;
  std::string sha256;   ///< of the PNG bytes (the result's JSON holds this, not the bytes)
  std::string png;      ///< the bytes, empty in a result read back from its JSON
};

struct JobResult {
  std::string job_id;
  /// job_spec_sha256 of the spec it was run from (set by the engine): a
  /// result copied over another job's, or left from another spec, is caught.
  std::string job_spec_sha256;
  std::string executor;  ///< which executor produced it ("rest-pose", "animate", ...)
  JobStatus status = JobStatus::Failed;
  std::string error;     ///< why Failed, empty otherwise
  /// True when the body and garments were moved through the motion frames;
  /// false when only the rest pose was verified (motion read, not applied).
  bool is_animated = false;
  int motion_file_frames = 0;
  std::vector<int> motion_frames;  ///< the selected source frames
  std::vector<FrameVerdict> verdicts;  ///< by frame, then garment
  std::vector<Violation> worst;        ///< deepest first, at most 10
  /// Over every verdict that has clearance: min of mins, min of p01, mean of means.
  bool has_clearance = false;
  double min_clearance = 0, p01_clearance = 0, mean_clearance = 0;
  /// The fit report: named numbers (e.g. "shirt.min_ease"), in insertion order.
  std::vector<std::pair<std::string, double>> fit;
  /// Free-form notes (e.g. what the executor did not do).
  std::vector<std::string> notes;
  /// Pictures of the worst violation (none for a clean or failed job).
  std::vector<JobPicture> pictures;
  /// Animated jobs with contact handling on: the frames' raw verdict (skin,
  /// deform, verify, without contact handling) beside the final one in
  /// `verdicts`, and the frames the response left unresolved.
  struct RawVerdicts {
    int frames_clean = 0, frames_penetrating = 0, frames_undecided = 0, frames_unresolved = 0;
  };
  std::optional<RawVerdicts> raw;
  /// Animated jobs with the continuous-time proof on (verify.continuous,
  /// docs/verify.md): the intervals between consecutive verified frames. A
  /// penetrating interval makes the job Penetrating, an undecided one
  /// Undecided when no verdict is worse; unchecked ones (the budget spent)
  /// are counted in the reports and leave the status to the rest.
  struct IntervalCounts {
    int checked = 0, clean = 0, penetrating = 0, undecided = 0, unchecked = 0;
  };
  std::optional<IntervalCounts> intervals;
};

/// Wall-clock milliseconds per stage (not part of the result, never compared).
struct JobTimings {
  std::vector<std::pair<std::string, double>> stages_ms;
  double total_ms = 0;
  int threads = 0;
  void add(const std::string& stage, double ms) { stages_ms.emplace_back(stage, ms); }
};

/// What the engine gives an executor beside the spec.
struct JobContext {
  /// RUN_DIR/cache: what jobs share, built once per run whatever the worker
  /// or Slurm task (core/shared_cache.h: the generated templates in
  /// templates/, the rigs and the refits), each checksummed and built under
  /// a lock; results do not depend on whether something came from it.
  /// Empty: none.
  std::filesystem::path cache_dir;
  /// cache_dir/templates (empty with cache_dir): where the generated
  /// mannequin and garment templates are kept.
  std::filesystem::path template_cache() const { return cache_dir.empty() ? cache_dir : cache_dir / "templates"; }
};

/// Runs one job. Throwing is allowed (the engine records the job as Failed
/// with the message); the result's job_id and status are the executor's to set.
using JobExecutor = std::function<JobResult(const JobSpec&, JobTimings&, const JobContext&)>;

/// The job status implied by its verdicts (worst first: Penetrating, TooClose,
/// Undecided, Clean); Clean for no verdict.
JobStatus status_of_verdicts(const std::vector<FrameVerdict>& verdicts);
/// The status a finished (not Failed) result must have: that of its
/// verdicts, made Penetrating by a penetrating interval, and Undecided by an
/// undecided interval when the verdicts are Clean (unchecked intervals leave it).
JobStatus status_of_verdicts_and_intervals(const JobResult& result);

/// SHA-256 (hex) of the job's identity text (job_identity_text): what the
/// job id abbreviates, in full.
std::string job_spec_sha256(const JobSpec& spec);
/// The id the spec's content stands for: the first 16 hex digits of job_spec_sha256.
std::string job_id_of(const JobSpec& spec);

/// What in `result` contradicts `spec` or itself, one sentence each (empty:
/// nothing): another job's id or spec checksum, a status other than its
/// verdicts and intervals imply, a Clean verdict with violations, verdicts
/// of frames or garments the job does not have, a garment of the job without
/// a verdict, selected frames other than the spec's, interval counts that do
/// not add up, an error on a finished job or none on a failed one.
std::vector<std::string> result_inconsistencies(const JobSpec& spec, const JobResult& result);

// JSON forms (docs/batch.md). Text is 2-space indented with a final newline,
// keys in a fixed order, so equal values give equal bytes.
std::string job_spec_to_json(const JobSpec& spec);
/// Throws InvalidInput naming `name` and the member.
JobSpec job_spec_from_json(const std::string& text, const std::string& name);
/// The canonical text hashed into JobSpec::id (the spec without id, paths or groups
/// order changes mattering only through checksums).
std::string job_identity_text(const JobSpec& spec);
/// The result's JSON ends with "checksum": the SHA-256 of the compact dump of
/// everything before it (canonical: fixed key order), so a result changed
/// after it was written (by hand, or a status edited) is recognised.
std::string job_result_to_json(const JobResult& result);
/// Parses a result (its checksum is not looked at; result_checksum_problem).
JobResult job_result_from_json(const std::string& text, const std::string& name);
/// Why the checksum of a result's JSON text does not hold, in words naming
/// `name` ("" when it holds). Text that is not JSON, or has no checksum,
/// does not hold.
std::string result_checksum_problem(const std::string& text, const std::string& name);
std::string job_timings_to_json(const std::string& job_id, const JobTimings& timings);

}  // namespace tryon::batch
