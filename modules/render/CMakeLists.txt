tryon_module(NAME render
  SOURCES
    src/image.cpp
    src/renderer.cpp
    src/video.cpp
    src/annotate.cpp
  PUBLIC_DEPS tryon::core
  PRIVATE_DEPS embree PNG::PNG TBB::tbb)
