#pragma once
// verify.continuous in the frame loop: the continuous-time proof of each
// interval between consecutive verified frames, per garment, on the
// positions as verified (after the contact step). Internal to animate.cpp.
#include "tryon/pipeline/pipeline_config.h"
#include "tryon/verify/continuous_verifier.h"
#include "tryon/verify/frame_verifier.h"

#include <nlohmann/json.hpp>

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace tryon::pipeline::internal {

/// The meshes at the first contact of a penetrating interval (for export).
struct ContactSubFrame {
  int from = -1, to = -1;
  double t = 0;  ///< fraction of the interval: the contact's t_hi, earliest over the garments
  MatrixX3dR body;
  std::vector<MatrixX3dR> garments;
};

class IntervalProof {
 public:
  IntervalProof(const PipelineConfig& c, const TriangleMesh& body, const std::vector<TriangleMesh>& garments);

  /// Frame k was verified with these final positions and reports: proves
  /// the interval from the previous verified frame (when there is one and
  /// the budget allows). With `want_sub_frame`, a penetrating interval's
  /// meshes at its first contact come back.
  std::optional<ContactSubFrame> after_frame(int k, const MatrixX3dR& body, const std::vector<const MatrixX3dR*>& garments,
                                             const std::vector<verify::FrameReport>& reports, bool want_sub_frame);

  /// Whether the interval from the previous verified frame to garment g at
  /// these positions (body: the body's) is proven clean; true when that
  /// interval will not be proven (no previous frame, the proof off or its
  /// budget spent). A side check, not recorded: the contact response asks it
  /// of an untangled garment before keeping it.
  bool interval_is_clean(std::size_t g, const MatrixX3dR& body, const MatrixX3dR& garment) const;

  bool any_penetrating() const { return penetrating_ > 0; }
  bool any_undecided() const { return undecided_ > 0; }
  /// Intervals between verified frames that were not proven (budget, or
  /// frames not all verified): never clean.
  int unchecked() const { return unchecked_; }
  int checked() const { return static_cast<int>(records_.size()); }
  int clean() const { return clean_; }
  double elapsed_ms() const { return ms_; }
  /// Milliseconds of each checked interval (for timings.json: the report
  /// itself stays the same bytes on every run).
  nlohmann::json times_json() const;

  /// report.json: "intervals" (one record per checked interval) and the
  /// verdict's "intervals" summary.
  nlohmann::json records_json(const std::vector<std::string>& garment_names) const;
  nlohmann::json verdict_json() const;

 private:
  struct Record {
    int from, to;
    std::vector<verify::IntervalReport> garments;
    verify::IntervalStatus status;  // the worst over the garments
  };
  std::optional<ContactSubFrame> sub_frame(const Record& r, const MatrixX3dR& body,
                                           const std::vector<const MatrixX3dR*>& garments) const;
  std::string mode_, off_reason_;
  double budget_;  // work units: face pairs tested plus queries
  double work_ = 0;
  std::vector<double> times_ms_;
  std::vector<std::unique_ptr<verify::ContinuousVerifier>> verifiers_;
  int previous_ = -1;
  MatrixX3dR previous_body_;
  std::vector<MatrixX3dR> previous_garments_;
  std::vector<verify::FrameStatus> previous_status_;
  std::vector<Record> records_;
  // The last side check per garment (interval_is_clean), reused when the
  // frame's final positions are those it checked: the same proof.
  struct SideCheck {
    MatrixX3dR body, garment;
    verify::IntervalReport report;
  };
  mutable std::vector<std::optional<SideCheck>> side_checks_;
  int clean_ = 0, penetrating_ = 0, undecided_ = 0, unchecked_ = 0;
  double ms_ = 0;
};

}  // namespace tryon::pipeline::internal
