# The whole try-on in one call (issue 9): tryon animate and tryon demo.
tryon_module(NAME pipeline
  SOURCES
    src/pipeline_config.cpp
    src/animate.cpp
    src/interval_proof.cpp
    src/cached_stages.cpp
    src/violation_picture.cpp
    src/frame_events.cpp
    src/frame_records.cpp
    src/viewer_track.cpp
    src/glb_output.cpp
  PUBLIC_DEPS tryon::core tryon::body tryon::motion tryon::render tryon::reshape tryon::verify nlohmann_json::nlohmann_json
  PRIVATE_DEPS tryon::io tryon::validate tryon::verify tryon::bind tryon::rig tryon::refit tryon::contact tryon::render tryon::report TBB::tbb ZLIB::ZLIB)
