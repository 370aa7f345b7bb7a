tryon_module(NAME body
  SOURCES
    src/template_field.cpp
    src/surface_mesher.cpp
    src/body_map.cpp
    src/measure.cpp
    src/mannequin.cpp
    src/garment.cpp
    src/template_cache.cpp
    src/population.cpp
  PUBLIC_DEPS tryon::core
  PRIVATE_DEPS TBB::tbb nlohmann_json::nlohmann_json CGAL::CGAL)
