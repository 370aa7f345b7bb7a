# Bottom to top: a module depends only on modules listed before it.
add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(validate)
add_subdirectory(motion)
add_subdirectory(verify)
add_subdirectory(body)
add_subdirectory(spatial)
add_subdirectory(bind)
