#pragma once
// The exit codes of the tryon program, one meaning each, everywhere (the
// commands that judge and the batch report that merges judgements). Where a
// run has several outcomes, the first of 4, 3, 5, 6 that applies wins: a failed
// job hides nothing, a proven violation outranks a missing proof.
namespace tryon::exit_code {

inline constexpr int kOk = 0;             ///< done; every verdict is clean
inline constexpr int kBadInput = 1;       ///< the input is wrong (the message names the file and element)
inline constexpr int kInternalError = 2;  ///< a bug or a resource failure
inline constexpr int kViolation = 3;      ///< a frame penetrates or is closer than the clearance asked
inline constexpr int kFailedJobs = 4;     ///< batch: a job failed, has no result or was interrupted
inline constexpr int kUndecided = 5;      ///< no proof either way for some frame (its reason is reported)
/// Done and proven clean, but the output is worse than the input in a way
/// the report names (refit: more garment self-intersections than it came with).
inline constexpr int kWorseThanInput = 6;

}  // namespace tryon::exit_code
