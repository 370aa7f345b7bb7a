tryon_module(NAME verify
  SOURCES
    src/point_in_mesh.cpp
    src/frame_verifier.cpp
    src/ccd.cpp
    src/continuous_verifier.cpp
    src/face_box_tree.cpp
    src/garment_scale.cpp
    src/report_io.cpp
  PUBLIC_DEPS tryon::core
  PRIVATE_DEPS tryon::validate TBB::tbb TBB::tbbmalloc nlohmann_json::nlohmann_json CGAL::CGAL)
