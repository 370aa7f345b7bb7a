tryon_module(NAME core
  SOURCES
    src/errors.cpp
    src/mesh.cpp
    src/geometry.cpp
    src/atomic_file.cpp
    src/file_lock.cpp
    src/checksum.cpp
    src/binary_file.cpp
    src/json_file.cpp
    src/number_text.cpp
    src/junit.cpp
    src/sha256.cpp
    src/embree_scene.cpp
    src/cgal_adapter.cpp
  PUBLIC_DEPS Eigen3::Eigen nlohmann_json::nlohmann_json
  # CGAL stays private: its -frounding-math and include paths reach only the
  # modules that include it (tryon/core/cgal_adapter.h among them), which link
  # CGAL::CGAL themselves.
  PRIVATE_DEPS CGAL::CGAL embree OpenSSL::Crypto)
