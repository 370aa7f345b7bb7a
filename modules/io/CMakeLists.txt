tryon_module(NAME io
  SOURCES
    src/obj.cpp
    src/ply.cpp
    src/mesh_io.cpp
    src/mhclo.cpp
  PUBLIC_DEPS tryon::core
  PRIVATE_DEPS OpenMeshCore)
# GCC 12 reports a false -Wmaybe-uninitialized inside OpenMesh's property
# container templates instantiated here (not in our code).
set_source_files_properties(src/mesh_io.cpp PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
