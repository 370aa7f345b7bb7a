tryon_module(NAME io
  SOURCES
    src/obj.cpp
    src/ply.cpp
    src/off.cpp
    src/stl.cpp
    src/mesh_io.cpp
    src/mhclo.cpp
    src/assimp_reader.cpp
    src/mtl.cpp
  PUBLIC_DEPS tryon::core
  PRIVATE_DEPS tryon_assimp)
