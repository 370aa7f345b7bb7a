#include "batch/batch_test_support.h"

#include "tryon/batch/manifest.h"
#include "tryon/batch/slurm.h"
#include "tryon/core/atomic_file.h"

#include <sys/wait.h>

#include <cstdlib>

using namespace tryon;

TEST_CASE("the sbatch script is a job array whose task i runs shard i of N", "[batch][slurm]") {
  batch::SlurmOptions o;
  o.partition = "debug";
  o.max_parallel = 3;
  o.cpus_per_task = 2;
  const std::string s = batch::slurm_array_script("/opt/tryon", "/runs/it's", 16, o);
  REQUIRE_THAT(s, Catch::StartsWith("#!/bin/bash\n"));
  REQUIRE_THAT(s, Catch::Contains("#SBATCH --array=0-15%3\n"));
  REQUIRE_THAT(s, Catch::Contains("#SBATCH --partition=debug\n"));
  REQUIRE_THAT(s, Catch::Contains("#SBATCH --cpus-per-task=2\n"));
  REQUIRE_THAT(s, Catch::Contains("exec '/opt/tryon' batch run '/runs/it'\\''s' --shard \"${SLURM_ARRAY_TASK_ID}/16\" --jobs 1 --threads 2\n"));
  // The #SBATCH --output line cannot quote a space.
  REQUIRE_THROWS_WITH(batch::slurm_array_script("/opt/tryon", "/runs/r 1", 16, o), Catch::Contains("no spaces"));
  o.shards = 4;
  o.max_parallel = 0;
  o.partition.clear();
  const std::string t = batch::slurm_array_script("/opt/tryon", "/r", 16, o);
  REQUIRE_THAT(t, Catch::Contains("#SBATCH --array=0-3\n"));
  REQUIRE_THAT(t, !Catch::Contains("--partition"));
  REQUIRE_THAT(t, Catch::Contains("--shard \"${SLURM_ARRAY_TASK_ID}/4\""));
  o.partition = "a;rm -rf /";
  REQUIRE_THROWS_AS(batch::slurm_array_script("/opt/tryon", "/r", 16, o), InvalidInput);
  o.partition = "debug,gpu";  // sbatch takes a list
  REQUIRE_THAT(batch::slurm_array_script("/opt/tryon", "/r", 16, o), Catch::Contains("#SBATCH --partition=debug,gpu\n"));
  o.partition = "debug,";
  REQUIRE_THROWS_AS(batch::slurm_array_script("/opt/tryon", "/r", 16, o), InvalidInput);
}

TEST_CASE("the Slurm time limit takes exactly the forms sbatch accepts", "[batch][slurm]") {
  for (const char* good : {"30", "30:00", "02:00:00", "100:00:00", "1-12", "2-00:30", "1-12:30:15", "UNLIMITED", "0"})
    REQUIRE(batch::is_slurm_time_limit(good));
  for (const char* bad : {"bogus", "", "1:2:3:4", "01:60", "1:00:61", "1-24", "-5", "1-", "1--2", "2h", "1.5",
                          "1-2-3", ":30", "30:"})
    REQUIRE_FALSE(batch::is_slurm_time_limit(bad));
  batch::SlurmOptions o;
  o.time_limit = "bogus";
  REQUIRE_THROWS_WITH(batch::slurm_array_script("/opt/tryon", "/r", 16, o), Catch::Contains("not a Slurm time limit"));
  o.time_limit = "1-12:00:00";
  REQUIRE_THAT(batch::slurm_array_script("/opt/tryon", "/r", 16, o), Catch::Contains("#SBATCH --time=1-12:00:00\n"));
  o.job_name = "my job";
  REQUIRE_THROWS_AS(batch::slurm_array_script("/opt/tryon", "/r", 16, o), InvalidInput);
}

TEST_CASE("write_slurm_script puts the script and its log folder in the run folder", "[batch][slurm]") {
  test::ScratchDir dir;
  const auto run = dir / "run";
  batch::write_plan(batch::plan_jobs(test::write_sphere_batch(dir.path())), run);
  const auto path = batch::write_slurm_script("/opt/tryon", run, {});
  REQUIRE(path == std::filesystem::absolute(run) / "slurm" / "batch.sbatch");
  REQUIRE(std::filesystem::is_directory(run / "slurm" / "logs"));
  REQUIRE_THAT(read_file_to_string(path), Catch::Contains("#SBATCH --array=0-15\n"));
}

TEST_CASE("a job array on a local Slurm cluster, one task cancelled and the array resubmitted, reports what one "
          "machine does",
          "[batch][slurm][cluster]") {
  // tests/batch/slurm_cluster.sh starts munged, slurmctld and slurmd in a
  // temporary folder and stops them again; it exits 77 when Slurm or root is
  // missing (a failure under CI=true).
  test::ScratchDir dir;
  const auto manifest = test::write_sphere_batch(dir.path(), 5);
  const std::string command = "bash '" + std::string(TRYON_SOURCE_DIR) + "/tests/batch/slurm_cluster.sh' '" +
                              TRYON_CLI_PATH + "' '" + manifest.string() + "' > '" + (dir / "log").string() + "' 2>&1";
  const int status = std::system(command.c_str());
  REQUIRE(WIFEXITED(status));
  const int rc = WEXITSTATUS(status);
  const std::string log = read_file_to_string(dir / "log");
  if (rc == 77 && !test::is_ci()) {
    test::skip_test(log);
    return;
  }
  INFO(log);
  REQUIRE(rc == 0);
  REQUIRE_THAT(log, Catch::Contains("] PASS: array job"));
  // The cancelled task left work, which the resubmission did.
  REQUIRE_THAT(log, !Catch::Contains("after cancelling task 0: 0 jobs"));
}
