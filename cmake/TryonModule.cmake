# tryon_module(NAME <name> SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# One static library per pipeline stage: headers in include/tryon/<name>/,
# sources in src/. The target is tryon_<name>, aliased tryon::<name>.
function(tryon_module)
  cmake_parse_arguments(M "" "NAME" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  set(target tryon_${M_NAME})
  add_library(${target} STATIC ${M_SOURCES})
  add_library(tryon::${M_NAME} ALIAS ${target})
  target_include_directories(${target} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(${target} PUBLIC ${M_PUBLIC_DEPS} PRIVATE ${M_PRIVATE_DEPS})
  tryon_warnings(${target})
endfunction()

function(tryon_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra)
endfunction()
