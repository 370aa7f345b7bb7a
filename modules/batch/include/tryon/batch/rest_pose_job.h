#pragma once
// The executor this branch can run: everything of a job except animation.
// It builds the body (generated mannequin from parameters, or a mesh file),
// the garments (generated for that body, or files), verifies the rest (bind)
// pose of each garment against the body with verify::SequenceVerifier, and
// reads the motion and applies the frame range and subsampling, recording
// the selected frames, without moving anything: the result says
// `animated: false` and notes it. The animate pipeline of issue 9 (reshape
// -> rig -> bind -> retarget -> per frame skin + deform + verify) is the
// JobExecutor that replaces it.
#include "tryon/batch/job.h"

namespace tryon::batch {

/// @pre spec came from a plan (files exist with the planned checksums; a
/// changed or missing file throws InvalidInput/IoError, which the engine
/// records as a failed job). Deterministic: equal specs give equal results.
JobResult run_rest_pose_job(const JobSpec& spec, JobTimings& timings, const JobContext& context = {});

/// The content of a planned input file; InvalidInput if it changed since the
/// plan (the job id stands for the planned content), IoError if unreadable.
std::string planned_file_content(const std::string& file, const std::string& sha256);

/// Appends one verifier report as a verdict of `res` (frame -1: the rest
/// pose) and its violations as candidates for `res.worst`.
void add_frame_verdict(JobResult& res, int frame, const std::string& garment, const verify::FrameReport& report);
/// Worst first: inside vertices by depth, then pairs; ties by frame, garment
/// and element, so the order depends only on the inputs.
void sort_violations(std::vector<Violation>& worst);
/// After the last verdict: the 10 worst violations (deepest inside vertices,
/// then pairs; ties by frame, garment, element), clearance over all verdicts,
/// and the status.
void finish_job_result(JobResult& res);

/// The verifier options of a job's "pipeline"/"verify" member.
verify::VerifyOptions verify_options_of(const JobSpec& spec);

}  // namespace tryon::batch
