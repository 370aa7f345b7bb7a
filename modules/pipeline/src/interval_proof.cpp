#include "interval_proof.h"

#include "tryon/core/timing.h"
#include "tryon/verify/report_io.h"

namespace tryon::pipeline::internal {

IntervalProof::IntervalProof(const PipelineConfig& c, const TriangleMesh& body, const std::vector<TriangleMesh>& garments)
    : mode_(c.verify.continuous), budget_(c.verify.continuous_budget) {
  if (mode_ == "off") return;
  if (!c.verify.every_frame) {
    // "on" with every_frame false is refused by the configuration check.
    off_reason_ = "verify.every_frame is false: intervals would join frames far apart";
    return;
  }
  for (const TriangleMesh& g : garments) verifiers_.push_back(std::make_unique<verify::ContinuousVerifier>(body, g));
  side_checks_.resize(verifiers_.size());
}

std::optional<ContactSubFrame> IntervalProof::after_frame(int k, const MatrixX3dR& body,
                                                         const std::vector<const MatrixX3dR*>& garments,
                                                         const std::vector<verify::FrameReport>& reports,
                                                         bool want_sub_frame) {
  std::optional<ContactSubFrame> sub;
  if (verifiers_.empty()) {
    if (mode_ != "off" && previous_ >= 0) ++unchecked_;
    previous_ = k;
    return sub;
  }
  if (previous_ >= 0) {
    if (mode_ == "auto" && work_ >= budget_) {
      ++unchecked_;
    } else {
      const auto t = Clock::now();
      Record r{previous_, k, {}, verify::IntervalStatus::Clean};
      for (std::size_t g = 0; g < garments.size(); ++g) {
        const std::optional<SideCheck>& side = side_checks_[g];
        if (side && side->body == body && side->garment == *garments[g])
          r.garments.push_back(side->report);
        else
          r.garments.push_back(
              verifiers_[g]->verify(previous_body_, previous_garments_[g], body, *garments[g], previous_status_[g]));
        work_ += static_cast<double>(r.garments.back().candidate_face_pairs + r.garments.back().primitive_queries);
        const verify::IntervalStatus s = r.garments.back().status;
        if (s == verify::IntervalStatus::Penetrating) r.status = s;
        else if (s == verify::IntervalStatus::Undecided && r.status == verify::IntervalStatus::Clean) r.status = s;
      }
      clean_ += r.status == verify::IntervalStatus::Clean;
      penetrating_ += r.status == verify::IntervalStatus::Penetrating;
      undecided_ += r.status == verify::IntervalStatus::Undecided;
      if (want_sub_frame) sub = sub_frame(r, body, garments);
      records_.push_back(std::move(r));
      times_ms_.push_back(ms_since(t));
      ms_ += times_ms_.back();
    }
  }
  for (std::optional<SideCheck>& side : side_checks_) side.reset();
  previous_ = k;
  previous_body_ = body;
  previous_garments_.resize(garments.size());
  previous_status_.resize(garments.size());
  for (std::size_t g = 0; g < garments.size(); ++g) {
    previous_garments_[g] = *garments[g];
    previous_status_[g] = reports[g].status;
  }
  return sub;
}

bool IntervalProof::interval_is_clean(std::size_t g, const MatrixX3dR& body, const MatrixX3dR& garment) const {
  if (verifiers_.empty() || previous_ < 0 || (mode_ == "auto" && work_ >= budget_)) return true;
  side_checks_[g] = SideCheck{body, garment,
                              verifiers_[g]->verify(previous_body_, previous_garments_[g], body, garment,
                                                    previous_status_[g])};
  return side_checks_[g]->report.status == verify::IntervalStatus::Clean;
}

std::optional<ContactSubFrame> IntervalProof::sub_frame(const Record& r, const MatrixX3dR& body,
                                                        const std::vector<const MatrixX3dR*>& garments) const {
  std::optional<double> t;
  for (const verify::IntervalReport& g : r.garments)
    if (g.contact && (!t || g.contact->t_hi < *t)) t = g.contact->t_hi;
  if (!t) return std::nullopt;
  ContactSubFrame sub{r.from, r.to, *t, previous_body_ + *t * (body - previous_body_), {}};
  for (std::size_t g = 0; g < garments.size(); ++g)
    sub.garments.push_back(previous_garments_[g] + *t * (*garments[g] - previous_garments_[g]));
  return sub;
}

nlohmann::json IntervalProof::records_json(const std::vector<std::string>& garment_names) const {
  nlohmann::json out = nlohmann::json::array();
  for (const Record& r : records_) {
    nlohmann::json per = nlohmann::json::array();
    for (std::size_t g = 0; g < r.garments.size(); ++g) {
      nlohmann::json j = verify::interval_to_json({"", "", r.garments[g]});
      j.erase("from");
      j.erase("to");
      j.erase("time_ms");  // in timings.json
      j["garment"] = garment_names[g];
      per.push_back(j);
    }
    out.push_back({{"from", r.from}, {"to", r.to}, {"status", verify::to_string(r.status)}, {"garments", per}});
  }
  return out;
}

nlohmann::json IntervalProof::times_json() const { return times_ms_; }

nlohmann::json IntervalProof::verdict_json() const {
  nlohmann::json j = {{"mode", mode_},
                      {"checked", checked()},
                      {"clean", clean_},
                      {"penetrating", penetrating_},
                      {"undecided", undecided_},
                      {"unchecked", unchecked_},
                      {"work", work_}};
  if (mode_ == "auto") j["budget"] = budget_;
  if (!off_reason_.empty()) j["not_checked_because"] = off_reason_;
  return j;
}

}  // namespace tryon::pipeline::internal
