// The plan's files in a run folder (docs/batch.md, "Run folder"):
// plan.json and jobs/<id>.json written once, atomically, and read back with
// every disagreement between them named.
#include "tryon/batch/manifest.h"

#include "tryon/core/atomic_file.h"
#include "tryon/core/errors.h"
#include "tryon/core/json_file.h"

#include <nlohmann/json.hpp>

#include <unistd.h>

#include <algorithm>
#include <set>

namespace tryon::batch {

namespace fs = std::filesystem;
using ojson = nlohmann::ordered_json;

std::string plan_to_json(const Plan& plan) {
  ojson j;
  j["format"] = "tryon-batch-plan";
  j["version"] = 1;
  j["name"] = plan.name;
  j["manifest"] = plan.manifest;
  j["manifest_sha256"] = plan.manifest_sha256;
  j["bodies"] = plan.bodies;
  j["garments"] = plan.garments;
  j["motions"] = plan.motions;
  ojson jobs = ojson::array();
  for (const JobSpec& s : plan.jobs)
    jobs.push_back({{"id", s.id}, {"body", s.body.id}, {"garment", s.garments.id}, {"motion", s.motion.id}});
  j["jobs"] = jobs;
  return j.dump(2) + "\n";
}

namespace {

// The same plan planned again: every jobs/<id>.json that is missing or not
// what the plan writes (a disk error, a hand edit) is written again.
void restore_job_specs(const Plan& plan, const fs::path& run_dir, std::vector<std::string>* restored) {
  for (const JobSpec& s : plan.jobs) {
    const fs::path path = run_dir / "jobs" / (s.id + ".json");
    const std::string spec = job_spec_to_json(s);
    std::error_code ec;
    if (fs::is_regular_file(path, ec) && read_file_to_string(path) == spec) continue;
    write_file_atomically(path, spec);
    if (restored) restored->push_back(s.id);
  }
}

}  // namespace

bool write_plan(const Plan& plan, const fs::path& run_dir_in, std::vector<std::string>* restored_job_specs) {
  const fs::path run_dir = fs::absolute(run_dir_in);
  const std::string text = plan_to_json(plan);
  std::error_code ec;
  if (fs::exists(run_dir, ec)) {
    if (!fs::is_directory(run_dir, ec)) throw InvalidInput(run_dir.string() + ": exists and is not a folder");
    if (fs::exists(run_dir / "plan.json", ec)) {
      if (read_file_to_string(run_dir / "plan.json") == text) {
        restore_job_specs(plan, run_dir, restored_job_specs);
        return false;
      }
      throw InvalidInput(run_dir.string() + ": holds another plan (plan.json differs); plan into a new folder");
    }
    if (!fs::is_empty(run_dir, ec)) throw InvalidInput(run_dir.string() + ": exists, is not empty and is not a run folder");
  }
  const fs::path parent = run_dir.parent_path();
  if (!fs::is_directory(parent, ec)) throw IoError("cannot create " + run_dir.string() + ": folder " + parent.string() + " does not exist");
  const fs::path tmp = parent / ("." + run_dir.filename().string() + ".plan-tmp-" + std::to_string(::getpid()));
  fs::remove_all(tmp, ec);
  try {
    fs::create_directory(tmp);
    for (const char* sub : {"jobs", "results", "timings", "logs", "locks"}) fs::create_directory(tmp / sub);
    for (const JobSpec& s : plan.jobs) {
      const std::string spec = job_spec_to_json(s);
      write_file_atomically(tmp / "jobs" / (s.id + ".json"), [&](std::ostream& o) { o << spec; });
    }
    write_file_atomically(tmp / "plan.json", [&](std::ostream& o) { o << text; });
    fs::rename(tmp, run_dir);  // replaces an empty folder, atomically
  } catch (const fs::filesystem_error& e) {
    fs::remove_all(tmp, ec);
    throw IoError("cannot create " + run_dir.string() + ": " + e.what());
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
  return true;
}

Plan read_plan(const fs::path& run_dir) {
  const fs::path path = run_dir / "plan.json";
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    throw InvalidInput(run_dir.string() + ": not a run folder (no plan.json; create one with `tryon batch plan`)");
  const nlohmann::json j = read_json_file(path);
  Plan plan;
  try {
    if (j.at("format") != "tryon-batch-plan") throw InvalidInput(path.string() + ": /format: expected \"tryon-batch-plan\"");
    plan.name = j.at("name").get<std::string>();
    plan.manifest = j.at("manifest").get<std::string>();
    plan.manifest_sha256 = j.at("manifest_sha256").get<std::string>();
    plan.bodies = j.at("bodies").get<std::vector<std::string>>();
    plan.garments = j.at("garments").get<std::vector<std::string>>();
    plan.motions = j.at("motions").get<std::vector<std::string>>();
    std::set<std::string> triples;
    for (const auto& e : j.at("jobs")) {
      JobSpec listed;
      listed.id = e.at("id").get<std::string>();
      listed.body.id = e.at("body").get<std::string>();
      listed.garments.id = e.at("garment").get<std::string>();
      listed.motion.id = e.at("motion").get<std::string>();
      triples.insert(listed.body.id + "|" + listed.garments.id + "|" + listed.motion.id);
      std::string problem;
      try {
        const JobSpec spec = read_job_spec(run_dir, listed.id);
        if (spec.body.id != listed.body.id || spec.garments.id != listed.garments.id || spec.motion.id != listed.motion.id)
          problem = (run_dir / "jobs" / (listed.id + ".json")).string() + ": its body, garment set or motion is not plan.json's";
        else
          plan.jobs.push_back(spec);
      } catch (const std::exception& x) {  // ours, and nlohmann's for a member of the wrong type
        problem = x.what();
      }
      // A job whose spec cannot be used keeps what plan.json says of it.
      if (!problem.empty()) plan.jobs.push_back(listed);
      plan.job_problems.push_back(problem);
    }
    // Every (body, garment set, motion) once: a job taken out of plan.json
    // would silently be one fewer job in the report.
    const std::size_t expected = plan.bodies.size() * plan.garments.size() * plan.motions.size();
    if (plan.jobs.size() != expected || triples.size() != expected)
      throw InvalidInput(path.string() + ": lists " + std::to_string(plan.jobs.size()) + " jobs (" +
                         std::to_string(triples.size()) + " distinct), not one per body x garment set x motion (" +
                         std::to_string(expected) + ")");
    for (const JobSpec& s : plan.jobs) {
      const auto known = [](const std::vector<std::string>& ids, const std::string& id) {
        return std::find(ids.begin(), ids.end(), id) != ids.end();
      };
      if (!known(plan.bodies, s.body.id) || !known(plan.garments, s.garments.id) || !known(plan.motions, s.motion.id))
        throw InvalidInput(path.string() + ": job " + s.id + " names a body, garment set or motion the plan does not list");
    }
  } catch (const nlohmann::json::exception& e) {
    throw InvalidInput(path.string() + ": " + e.what());
  }
  return plan;
}

JobSpec read_job_spec(const fs::path& run_dir, const std::string& id) {
  const fs::path path = run_dir / "jobs" / (id + ".json");
  JobSpec spec;
  try {
    spec = job_spec_from_json(read_file_to_string(path), path.string());
  } catch (const nlohmann::json::exception& e) {
    throw InvalidInput(path.string() + ": " + e.what());
  }
  if (spec.id != id) throw InvalidInput(path.string() + ": holds job " + spec.id + ", expected " + id);
  if (job_id_of(spec) != id)
    throw InvalidInput(path.string() + ": its content is not that of job " + id + " (changed after the plan: its "
                       "content stands for job " + job_id_of(spec) + ")");
  return spec;
}

}  // namespace tryon::batch
