# `cmake --install <build> --prefix <p>` puts the tryon program in <p>/bin,
# the modules' static libraries and headers in <p>/lib and <p>/include, and
# a package configuration, so that another CMake project can write
#   find_package(tryon 0.1 CONFIG REQUIRED)
#   target_link_libraries(app PRIVATE tryon::verify tryon::io)
# (tests/install/ builds such a project against a fresh install).
include(CMakePackageConfigHelpers)
set(TRYON_CMAKE_INSTALL_DIR "${CMAKE_INSTALL_LIBDIR}/cmake/tryon")
install(EXPORT tryonTargets NAMESPACE tryon:: DESTINATION "${TRYON_CMAKE_INSTALL_DIR}")
configure_package_config_file(cmake/tryonConfig.cmake.in "${CMAKE_CURRENT_BINARY_DIR}/tryonConfig.cmake"
  INSTALL_DESTINATION "${TRYON_CMAKE_INSTALL_DIR}")
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/tryonConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/tryonConfig.cmake" "${CMAKE_CURRENT_BINARY_DIR}/tryonConfigVersion.cmake"
  DESTINATION "${TRYON_CMAKE_INSTALL_DIR}")
