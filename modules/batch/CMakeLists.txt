tryon_module(NAME batch
  SOURCES
    src/animate_job.cpp
    src/feasibility.cpp
    src/job.cpp
    src/job_pictures.cpp
    src/manifest.cpp
    src/plan_io.cpp
    src/manifest_yaml.cpp
    src/rest_pose_job.cpp
    src/runner.cpp
    src/report.cpp
    src/slurm.cpp
    src/stored_result.cpp
  PUBLIC_DEPS tryon::core tryon::body tryon::verify
  PRIVATE_DEPS tryon::pipeline tryon::render tryon::report tryon::reshape tryon::io tryon::motion TBB::tbb nlohmann_json::nlohmann_json ${YAML_LIBRARY})
target_include_directories(tryon_batch PRIVATE ${YAML_INCLUDE_DIR})
