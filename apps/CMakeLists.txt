add_subdirectory(tryon)
