#include "batch/batch_test_support.h"

#include "tryon/batch/manifest.h"
#include "tryon/core/file_lock.h"
#include "tryon/core/mesh.h"
#include "tryon/io/mesh_io.h"

#include <fcntl.h>
#include <spawn.h>
#include <unistd.h>

#include <cmath>
#include <sstream>

extern char** environ;

namespace tryon::test {

std::string short_clip_bvh(int frames, double amplitude_deg) {
  std::ostringstream s;
  s << "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
       "  JOINT Spine\n  {\n    OFFSET 0 12 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
       "    JOINT LeftArm\n    {\n      OFFSET 17 30 0\n      CHANNELS 3 Zrotation Xrotation Yrotation\n"
       "      End Site\n      {\n        OFFSET 50 0 0\n      }\n    }\n"
       "    JOINT RightArm\n    {\n      OFFSET -17 30 0\n      CHANNELS 3 Zrotation Xrotation Yrotation\n"
       "      End Site\n      {\n        OFFSET -50 0 0\n      }\n    }\n  }\n"
       "  JOINT LeftUpLeg\n  {\n    OFFSET 10 -5 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
       "    End Site\n    {\n      OFFSET 0 -85 0\n    }\n  }\n"
       "  JOINT RightUpLeg\n  {\n    OFFSET -10 -5 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
       "    End Site\n    {\n      OFFSET 0 -85 0\n    }\n  }\n}\nMOTION\n";
  s << "Frames: " << frames << "\nFrame Time: 0.04\n";
  for (int f = 0; f < frames; ++f) {
    const double a = amplitude_deg * std::sin(f * 0.7);
    s << "0 92 0 0 0 0  0 0 0  " << a << " 0 0  " << -a << " 0 0  0 0 0  0 0 0\n";
  }
  return s.str();
}

std::filesystem::path write_sphere_batch(const std::filesystem::path& dir, int body_subdivisions) {
  const double radii[4] = {1.00, 1.05, 1.10, 1.15};
  for (int b = 0; b < 4; ++b) io::write_mesh(dir / ("body_" + std::to_string(b) + ".obj"), make_icosphere(body_subdivisions, radii[b]));
  io::write_mesh(dir / "loose.obj", make_icosphere(3, 1.30));
  io::write_mesh(dir / "tight.obj", make_icosphere(3, 1.12));
  write_text(dir / "wave.bvh", short_clip_bvh(10, 30));
  write_text(dir / "turn.bvh", short_clip_bvh(6, 60));
  const std::filesystem::path manifest = dir / "manifest.json";
  write_text(manifest, R"({
  "format": "tryon-batch-manifest",
  "version": 1,
  "name": "spheres",
  "bodies": [
    {"id": "b0", "file": "body_0.obj"},
    {"id": "b1", "file": "body_1.obj"},
    {"id": "b2", "file": "body_2.obj"},
    {"id": "b3", "file": "body_3.obj"}
  ],
  "garments": [
    {"id": "loose", "file": "loose.obj"},
    {"id": "tight", "file": "tight.obj"}
  ],
  "motions": [
    {"id": "wave", "file": "wave.bvh", "step": 3},
    {"id": "turn", "file": "turn.bvh", "first": 1, "last": 5}
  ],
  "pipeline": {"executor": "rest-pose"}
}
)");
  return manifest;
}

namespace fs = std::filesystem;

fs::path planned_spheres(const ScratchDir& dir, const std::string& name) {
  const fs::path manifest = fs::exists(dir / "manifest.json") ? dir / "manifest.json" : write_sphere_batch(dir.path());
  batch::write_plan(batch::plan_jobs(manifest), dir / name);
  return dir / name;
}

batch::RunOptions cli_workers(int jobs) {
  batch::RunOptions o;
  o.jobs = jobs;
  o.worker = TRYON_CLI_PATH;
  o.worker_args = {"batch", "worker"};
  return o;
}

int count_results(const fs::path& run) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(run / "results"))
    n += e.path().extension() == ".json" && e.path().filename().string()[0] != '.';
  return n;
}

pid_t spawn_tryon(const std::vector<std::string>& args, const fs::path& log) {
  std::vector<std::string> all = {TRYON_CLI_PATH};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 2, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  pid_t pid = -1;
  REQUIRE(::posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ) == 0);
  posix_spawn_file_actions_destroy(&actions);
  return pid;
}

HeldJobLock::HeldJobLock(const fs::path& run, const std::string& id)
    : lock_(std::make_unique<FileLock>(run / "locks" / (id + ".lock"))) {}
void HeldJobLock::release() { lock_.reset(); }

}  // namespace tryon::test
