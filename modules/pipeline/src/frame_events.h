#pragma once
// Violation events: runs of consecutive verified frames with a violation,
// so that a report shows the worst frame of each distinct event instead of
// three neighbouring frames of one (issue 22). Internal to animate.cpp.
#include "tryon/pipeline/animate.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace tryon::pipeline::internal {

struct ViolationEvent {
  int first_frame = 0, last_frame = 0;  ///< output frame indices, inclusive
  int violating_frames = 0;             ///< verified frames with a violation in it
  int worst_frame = 0;                  ///< deepest, then most violations, then earliest
  double max_depth = 0;                 ///< metres, at the worst frame
  long long violations = 0;             ///< inside + crossing + touching or too close, at the worst frame
  std::string garment, body_part;       ///< of the worst frame's deepest violation (final verdict only)
};

/// The events of the final verdict (`raw` false) or of the raw one. A
/// verified frame without a violation ends an event; an unverified frame
/// (verify.every_frame off) does not.
std::vector<ViolationEvent> violation_events(const std::vector<FrameVerdict>& frames,
                                             const std::vector<std::string>& garment_names, bool raw);

/// Indices of events, worst first (deeper, then more violations, then earlier).
std::vector<int> events_by_severity(const std::vector<ViolationEvent>& events);

nlohmann::json events_to_json(const std::vector<ViolationEvent>& events, const std::vector<FrameVerdict>& frames);

}  // namespace tryon::pipeline::internal
