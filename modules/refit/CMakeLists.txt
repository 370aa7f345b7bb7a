tryon_module(NAME refit
  SOURCES
    src/refit_garment.cpp
  PUBLIC_DEPS tryon::core tryon::bind tryon::verify
  PRIVATE_DEPS tryon::validate tryon::spatial TBB::tbb)
