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

/// A verified frame's final verdict in words: "clean"; "undecided" when no
/// violation was found but it is not proven clean; else "unresolved" (the
/// contact response could not clear it) or "penetrating". The video's
/// labels, the viewer and report.json's `frames[].status` use it, so the
/// page shows what the pictures say.
std::string frame_status_text(const FrameVerdict& fv);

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
