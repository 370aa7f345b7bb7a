# tryon_module(NAME <name> SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# One static library per pipeline stage: headers in include/tryon/<name>/,
# sources in src/. The target is tryon_<name>, aliased tryon::<name>, and
# installed under that name too (`find_package(tryon)` gives tryon::<name>,
# cmake/tryonConfig.cmake.in).
function(tryon_module)
  cmake_parse_arguments(M "" "NAME" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  set(target tryon_${M_NAME})
  add_library(${target} STATIC ${M_SOURCES})
  add_library(tryon::${M_NAME} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${M_NAME})
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${target} PUBLIC ${M_PUBLIC_DEPS} PRIVATE ${M_PRIVATE_DEPS})
  # Our headers are C++17: a project using the installed libraries gets it too.
  target_compile_features(${target} PUBLIC cxx_std_17)
  tryon_warnings(${target})
  install(TARGETS ${target} EXPORT tryonTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()

function(tryon_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra)
endfunction()
