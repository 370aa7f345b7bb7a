# The measure definitions in data/measure/ are compiled in (the command line
# measures bodies without a source tree); editing them re-runs CMake.
set(TRYON_MEASURE_DATA ${PROJECT_SOURCE_DIR}/data/measure)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             ${TRYON_MEASURE_DATA}/makehuman.json ${TRYON_MEASURE_DATA}/mannequin.json)
file(READ ${TRYON_MEASURE_DATA}/makehuman.json TRYON_MEASURE_MAKEHUMAN_JSON)
file(READ ${TRYON_MEASURE_DATA}/mannequin.json TRYON_MEASURE_MANNEQUIN_JSON)
configure_file(src/measure_data.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/measure_data.cpp @ONLY)

tryon_module(NAME reshape
  SOURCES
    src/measure.cpp
    src/measure_svg.cpp
    src/makehuman.cpp
    src/makehuman_fit.cpp
    src/feasibility.cpp
    src/shape_model.cpp
    ${CMAKE_CURRENT_BINARY_DIR}/measure_data.cpp
  PUBLIC_DEPS tryon::core tryon::body Eigen3::Eigen
  PRIVATE_DEPS tryon::io tryon::validate TBB::tbb nlohmann_json::nlohmann_json CGAL::CGAL)
