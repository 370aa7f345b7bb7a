tryon_module(NAME bind
  SOURCES
    src/garment_binding.cpp
    src/binding_io.cpp
  PUBLIC_DEPS tryon::core tryon::spatial
  PRIVATE_DEPS TBB::tbb)
