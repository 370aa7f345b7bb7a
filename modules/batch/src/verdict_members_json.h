#pragma once
// The members of a job result that animated jobs add beside the frames'
// verdicts (JobResult::raw, JobResult::intervals), written the same way into
// results/<id>.json and the batch report.json.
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

/// {"checked", "clean", "penetrating", "undecided", "unchecked"}, or null
/// when the job has no continuous-time proof.
inline nlohmann::ordered_json interval_counts_to_json(const JobResult& r) {
  if (!r.intervals) return nullptr;
  return {{"checked", r.intervals->checked},
          {"clean", r.intervals->clean},
          {"penetrating", r.intervals->penetrating},
          {"undecided", r.intervals->undecided},
          {"unchecked", r.intervals->unchecked}};
}

}  // namespace tryon::batch::internal
