#pragma once
// The raw-verdict member of a job result (JobResult::raw), written the same
// way into results/<id>.json and the batch report.json.
#include "tryon/batch/job.h"

#include <nlohmann/json.hpp>

namespace tryon::batch::internal {

/// {"frames_clean", "frames_penetrating", "frames_undecided",
/// "frames_unresolved"}, or null when the job has no raw verdict.
inline nlohmann::ordered_json raw_verdicts_to_json(const JobResult& r) {
  if (!r.raw) return nullptr;
  return {{"frames_clean", r.raw->frames_clean},
          {"frames_penetrating", r.raw->frames_penetrating},
          {"frames_undecided", r.raw->frames_undecided},
          {"frames_unresolved", r.raw->frames_unresolved}};
}

}  // namespace tryon::batch::internal
