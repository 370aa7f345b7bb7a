#pragma once
// report.json's per-frame records and the run's verdict counts, from the
// frame loop's verdicts (docs/pipeline.md, docs/contact.md). Internal to
// the pipeline module.
#include "tryon/pipeline/animate.h"
#include "tryon/pipeline/pipeline_config.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace tryon::pipeline::internal {

/// "frames": per output frame its verdict totals and per garment counts,
/// the raw verdict when contact handling is on, the body contact when it
/// resolved anything (`resolve_body`: rig.contact "resolve"), the response.
nlohmann::json frame_records_json(const std::vector<FrameVerdict>& frames, const std::vector<std::string>& names,
                                  bool contact_on, bool resolve_body);

/// "verdict" without "rest_pose" and "intervals" (the caller's): frame
/// counts final and raw, unresolved frames, what the contact did.
nlohmann::json frames_verdict_json(const std::vector<FrameVerdict>& frames, bool all_clean, bool contact_on,
                                   const PipelineConfig& c);

}  // namespace tryon::pipeline::internal
