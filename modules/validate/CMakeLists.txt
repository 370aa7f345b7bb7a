tryon_module(NAME validate
  SOURCES
    src/mesh_report.cpp
    src/intersections.cpp
    src/vertex_stars.cpp
    src/repair.cpp
    src/crossings_made.cpp
    src/untangle.cpp
  PUBLIC_DEPS tryon::core nlohmann_json::nlohmann_json
  PRIVATE_DEPS TBB::tbb TBB::tbbmalloc CGAL::CGAL)
