tryon_module(NAME spatial
  SOURCES
    src/nearest_triangles.cpp
    src/brute_force.cpp
    src/uniform_grid.cpp
    src/aabb_tree.cpp
  PUBLIC_DEPS tryon::core
  PRIVATE_DEPS TBB::tbb CGAL::CGAL)
