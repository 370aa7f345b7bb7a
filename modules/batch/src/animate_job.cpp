#include "tryon/batch/animate_job.h"

#include "tryon/batch/rest_pose_job.h"

#include "job_pictures.h"
#include "tryon/core/timing.h"
#include "tryon/render/image.h"
#include "tryon/core/errors.h"
#include "tryon/pipeline/animate.h"

#include <nlohmann/json.hpp>

#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <optional>

namespace tryon::batch {

namespace {

namespace fs = std::filesystem;
// A fresh folder for the pipeline's outputs, removed with its content.
class TemporaryFolder {
 public:
  TemporaryFolder() {
    std::string pattern = (fs::temp_directory_path() / "tryon-job-XXXXXX").string();
    if (!mkdtemp(pattern.data())) throw IoError("cannot create a temporary folder in " + fs::temp_directory_path().string());
    path_ = pattern;
  }
  ~TemporaryFolder() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TemporaryFolder(const TemporaryFolder&) = delete;
  TemporaryFolder& operator=(const TemporaryFolder&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

pipeline::PipelineConfig config_of(const JobSpec& spec) {
  const nlohmann::json p = nlohmann::json::parse(spec.pipeline_json);
  nlohmann::json animate = p.contains("animate") ? p.at("animate") : nlohmann::json::object();
  if (!animate.is_object()) throw InvalidInput("job " + spec.id + ": /pipeline/animate must be an object");
  // The pipeline's own outputs go to a temporary folder that is discarded:
  // no pictures, glb or video (the job's worst-case picture is asked for
  // separately, AnimateOptions::violation_pictures).
  if (!animate.contains("output")) animate["output"] = nlohmann::json::object();
  if (!animate["output"].is_object()) throw InvalidInput("job " + spec.id + ": /pipeline/animate/output must be an object");
  for (const char* key : {"pictures", "glb", "video"}) animate["output"][key] = false;
  // The worst-case picture's panels: square, unless the manifest sets a size.
  for (const char* key : {"width", "height"})
    if (!animate["output"].contains(key)) animate["output"][key] = kWorstPicturePanel;
  pipeline::PipelineConfig c = pipeline::parse_pipeline_config(animate, "job " + spec.id + ": /pipeline/animate");
  const verify::VerifyOptions vo = verify_options_of(spec);
  c.verify.allow_contact = vo.allow_contact;
  c.verify.clearance_threshold = vo.clearance_threshold;
  c.verify.compute_clearance = vo.compute_clearance;
  c.verify.check_body_self_intersections = vo.check_body_self_intersections;

  // Body: a reshape of the default mannequin, or a file.
  c.body = pipeline::BodySource{};
  c.reshape.reset();
  if (spec.body.kind == BodySource::Kind::File) {
    planned_file_content(spec.body.file, spec.body.file_sha256);
    c.body.file = spec.body.file;
    c.body.scale = spec.body.scale;
    c.body.groups = spec.body.groups;
  } else {
    if (spec.body.template_name != "mannequin")
      throw InvalidInput("body " + spec.body.id + ": unknown template \"" + spec.body.template_name + "\"");
    c.body.faces = spec.body.faces;
    c.body.seed = spec.body.seed;
    c.reshape = spec.body.parameters;
  }
  // Garments.
  c.garments.clear();
  for (const GarmentItem& it : spec.garments.items) {
    pipeline::GarmentSource g;
    if (it.kind == GarmentItem::Kind::File) {
      planned_file_content(it.file, it.file_sha256);
      g.file = it.file;
      g.scale = it.scale;
      g.groups = it.groups;
    } else {
      g.generate = body::to_string(it.type);
      g.ease = it.ease;
      g.faces = it.faces;
    }
    c.garments.push_back(g);
  }
  // Motion: exactly the planned frames.
  planned_file_content(spec.motion.file, spec.motion.file_sha256);
  c.motion.bvh = spec.motion.file;
  c.motion.first_frame = spec.motion.first;
  c.motion.last_frame = spec.motion.last;
  c.motion.step = spec.motion.step;
  pipeline::check_pipeline_config(c);
  return c;
}

}  // namespace

JobResult run_animate_job(const JobSpec& spec, JobTimings& timings, const JobContext& context) {
  JobResult res;
  res.job_id = spec.id;
  res.executor = "animate";
  const auto t0 = Clock::now();
  const pipeline::PipelineConfig config = config_of(spec);
  pipeline::AnimateOptions options;
  options.observer = [&](int source_frame, std::size_t garment, const verify::FrameReport& r) {
    add_frame_verdict(res, source_frame, spec.garments.items[garment].name, r);
  };
  // The worst violation's picture, drawn by the pipeline once every frame is verified.
  std::optional<Violation> pictured;
  if (wants_pictures(spec))
    options.violation_pictures = [&]() {
      std::vector<pipeline::ViolationPictureRequest> requests;
      pictured = worst_violation(res);
      if (pictured)
        requests.push_back({pictured->frame, Eigen::Vector3d(pictured->x, pictured->y, pictured->z), pictured->depth,
                            "worst.png"});
      return requests;
    };
  const TemporaryFolder out;
  options.cache_dir = context.cache_dir.empty() ? out.path() / "cache" : context.cache_dir;
  options.template_cache = context.template_cache();
  const pipeline::AnimationResult a = pipeline::run_animation(config, out.path(), {}, options);
  res.is_animated = true;
  res.motion_file_frames = a.report.at("motion").at("source_frames");
  for (const pipeline::FrameVerdict& f : a.frames) res.motion_frames.push_back(f.source_frame);
  if (a.report.at("verdict").contains("raw")) {
    const nlohmann::json& raw = a.report.at("verdict").at("raw");
    res.raw = JobResult::RawVerdicts{raw.at("frames_clean").get<int>(), raw.at("frames_penetrating").get<int>(),
                                     raw.at("frames_undecided").get<int>(),
                                     a.report.at("verdict").at("frames_unresolved").get<int>()};
  }
  const nlohmann::json& iv = a.report.at("verdict").at("intervals");
  if (iv.at("mode") != "off")
    res.intervals = JobResult::IntervalCounts{iv.at("checked").get<int>(), iv.at("clean").get<int>(),
                                              iv.at("penetrating").get<int>(), iv.at("undecided").get<int>(),
                                              iv.at("unchecked").get<int>()};
  // The fit report: per garment, what the refit found and left.
  // Keyed by the job's garment names (the manifest's), in garment order.
  const nlohmann::json& fits = a.report.at("fit");
  for (std::size_t i = 0; i < fits.size() && i < spec.garments.items.size(); ++i) {
    const nlohmann::json& f = fits[i];
    const std::string& g = spec.garments.items[i].name;
    res.fit.emplace_back(g + ".inside_template", f.at("inside_template").get<double>());
    res.fit.emplace_back(g + ".inside_after", f.at("inside_after").get<double>());
    res.fit.emplace_back(g + ".ease_abs_change_median_m", f.at("ease_abs_change_median_m").get<double>());
    res.fit.emplace_back(g + ".refit_clean", f.at("clean").get<bool>() ? 1.0 : 0.0);
  }
  res.fit.emplace_back("body.vertices", a.report.at("inputs").at("body").at("vertices").get<double>());
  finish_job_result(res);
  if (pictured) attach_worst_picture(res, *pictured, render::read_png(out.path() / "worst.png"));
  for (auto it = a.report.at("timings").begin(); it != a.report.at("timings").end(); ++it)
    if (it.value().is_number_float()) timings.add(it.key(), it.value().get<double>());
  timings.add("job", ms_since(t0));
  return res;
}

JobExecutor executor_of(const JobSpec& spec) {
  const nlohmann::json p = nlohmann::json::parse(spec.pipeline_json);
  const std::string name = p.value("executor", std::string("animate"));
  if (name == "animate") return run_animate_job;
  if (name == "rest-pose") return run_rest_pose_job;
  throw InvalidInput("job " + spec.id + ": /pipeline/executor \"" + name + "\" is not \"animate\" or \"rest-pose\"");
}

}  // namespace tryon::batch
