#pragma once
// Shared by the batch tests: a small batch whose jobs are cheap (sphere
// bodies and shells read from files, short stick-figure clips), so the engine
// (plan, run, kill, resume, report) is what the tests spend time on.
#include "support/test_support.h"

#include "tryon/batch/runner.h"
#include "tryon/core/file_lock.h"

#include <sys/types.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace tryon::test {

/// Writes into `dir`: bodies body_0..3.obj (icospheres, 20 x 4^subdivisions
/// faces, default 5,120, radii
/// 1.00, 1.05, 1.10, 1.15), garments loose.obj (radius 1.30) and tight.obj
/// (radius 1.12: inside body_3, so that job penetrates), motions wave.bvh
/// (10 frames) and turn.bvh (6 frames); and manifest.json listing them
/// (4 bodies x 2 garments x 2 motions = 16 jobs). Returns the manifest path.
std::filesystem::path write_sphere_batch(const std::filesystem::path& dir, int body_subdivisions = 4);

/// A stick-figure BVH with `frames` frames (y up, centimetres).
std::string short_clip_bvh(int frames, double amplitude_deg);

/// The sphere batch (written into `dir` if its manifest is not there yet)
/// planned into dir/name; returns the run folder.
std::filesystem::path planned_spheres(const ScratchDir& dir, const std::string& name);

/// Run options whose workers are the tryon program (`tryon batch worker`).
batch::RunOptions cli_workers(int jobs);

/// Files results/<id>.json (temporaries not counted).
int count_results(const std::filesystem::path& run);

/// Starts the tryon program with `args`, its stderr appended to `log`; returns its pid.
pid_t spawn_tryon(const std::vector<std::string>& args, const std::filesystem::path& log);

/// Holds a job's lock (locks/<id>.lock, flock) while alive, as a running
/// worker would: a worker that gets the job waits for it.
class HeldJobLock {
 public:
  HeldJobLock(const std::filesystem::path& run, const std::string& id);
  void release();

 private:
  std::unique_ptr<FileLock> lock_;
};

}  // namespace tryon::test
