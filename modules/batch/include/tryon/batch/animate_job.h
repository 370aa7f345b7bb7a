#pragma once
// The executor of batch jobs: the animate pipeline (pipeline::run_animation,
// docs/pipeline.md) on the job's body, garment set and motion frames. The
// body is generated from the job's parameters as a reshape of the default
// mannequin (the template its generated garments are made for, and refitted
// from) or read from its file; the motion is the job's file, frames first,
// first + step, ... <= last. The job's "pipeline"/"animate" member is a
// pipeline configuration (JSON, docs/pipeline.md) whose body, garments and
// motion the job sets; pictures, glb and video are off unless it turns them
// on. The pipeline's outputs go to a temporary folder that is removed; the
// result holds the rest-pose verdict (frame -1) and one verdict per verified
// frame and garment, with the worst violations.
#include "tryon/batch/job.h"

namespace tryon::batch {

/// @pre spec came from a plan (files exist with the planned checksums).
/// Deterministic: equal specs give equal results. Throws for bad input (the
/// engine records a failed job).
JobResult run_animate_job(const JobSpec& spec, JobTimings& timings, const JobContext& context = {});

/// The executor a job's "pipeline"/"executor" names: "animate" (the default)
/// or "rest-pose" (rest_pose_job.h: only the rest pose, no motion applied).
/// Throws InvalidInput for another name.
JobExecutor executor_of(const JobSpec& spec);

}  // namespace tryon::batch
