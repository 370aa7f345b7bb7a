#pragma once
// Stage timings in milliseconds, for reports and timings.json. Timings are
// never part of a verdict: outputs that must be the same bytes on every run
// keep them apart.
#include <chrono>

namespace tryon {

using Clock = std::chrono::steady_clock;

/// Milliseconds from `t` to now.
inline double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

}  // namespace tryon
