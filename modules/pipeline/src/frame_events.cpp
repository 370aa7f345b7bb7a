#include "frame_events.h"

#include <algorithm>
#include <numeric>
#include <tuple>

namespace tryon::pipeline::internal {

namespace {

struct FrameSeverity {
  bool violating = false;
  double depth = 0;
  long long violations = 0;
  std::string garment, body_part;
};

FrameSeverity severity(const FrameVerdict& fv, const std::vector<std::string>& names, bool raw) {
  FrameSeverity s;
  const std::vector<GarmentFrameVerdict>& garments = raw ? fv.raw_garments : fv.garments;
  double deepest = -1;
  for (std::size_t g = 0; g < garments.size(); ++g) {
    const GarmentFrameVerdict& gv = garments[g];
    if (gv.status != "penetrating" && gv.status != "too_close") continue;
    s.violating = true;
    s.violations += gv.inside_vertices + gv.intersecting_pairs + gv.other_violations;
    if (gv.max_depth > deepest) {
      deepest = gv.max_depth;
      s.garment = g < names.size() ? names[g] : "";
      s.body_part = gv.violation_body_part;
    }
  }
  s.depth = std::max(0.0, deepest);
  return s;
}

// The order of worst: deeper, then more violations (earlier on ties, by the caller's stable order).
bool worse(double depth_a, long long count_a, double depth_b, long long count_b) {
  return std::tie(depth_a, count_a) > std::tie(depth_b, count_b);
}

}  // namespace

std::vector<ViolationEvent> violation_events(const std::vector<FrameVerdict>& frames,
                                             const std::vector<std::string>& garment_names, bool raw) {
  std::vector<ViolationEvent> events;
  bool open = false;
  for (const FrameVerdict& fv : frames) {
    if (fv.garments.empty()) continue;  // not verified
    const FrameSeverity s = severity(fv, garment_names, raw);
    if (!s.violating) {
      open = false;
      continue;
    }
    if (!open) {
      events.push_back({fv.frame, fv.frame, 0, fv.frame, s.depth, s.violations, s.garment, s.body_part});
      open = true;
    }
    ViolationEvent& e = events.back();
    e.last_frame = fv.frame;
    ++e.violating_frames;
    if (worse(s.depth, s.violations, e.max_depth, e.violations)) {
      e.worst_frame = fv.frame;
      e.max_depth = s.depth;
      e.violations = s.violations;
      e.garment = s.garment;
      e.body_part = s.body_part;
    }
  }
  return events;
}

std::vector<int> events_by_severity(const std::vector<ViolationEvent>& events) {
  std::vector<int> order(events.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return worse(events[a].max_depth, events[a].violations, events[b].max_depth, events[b].violations);
  });
  return order;
}

nlohmann::json events_to_json(const std::vector<ViolationEvent>& events, const std::vector<FrameVerdict>& frames) {
  nlohmann::json out = nlohmann::json::array();
  for (const ViolationEvent& e : events) {
    nlohmann::json j = {{"first_frame", e.first_frame},
                        {"last_frame", e.last_frame},
                        {"start_s", frames[e.first_frame].time_s},
                        {"end_s", frames[e.last_frame].time_s},
                        {"violating_frames", e.violating_frames},
                        {"worst_frame", e.worst_frame},
                        {"max_depth_m", e.max_depth},
                        {"violations", e.violations}};
    if (!e.garment.empty()) j["garment"] = e.garment;
    if (!e.body_part.empty()) j["body_part"] = e.body_part;
    out.push_back(j);
  }
  return out;
}

}  // namespace tryon::pipeline::internal
