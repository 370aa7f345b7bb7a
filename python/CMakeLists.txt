# The Python package `tryon` (issue 27): a pybind11 module `tryon._tryon`
# over the modules, and the pure-Python package around it, laid out in
# <build>/python/tryon so that PYTHONPATH=<build>/python imports it.
#
# Debian's interpreter is used (/usr/bin/python3, where python3-numpy and
# python3-pytest install), not a python3 found first on PATH.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python 3.9 COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(STATUS "Python package not built: needs Debian's pybind11-dev and python3-dev (.ci/deps installs them)")
  if(TRYON_BUILD_TESTS)
    # Shown as a skip, never as a pass.
    add_test(NAME "python: the package's tests (pytest)" COMMAND ${CMAKE_COMMAND} -E echo
             "skipped: the Python package was not built (pybind11-dev, python3-dev missing)")
    set_tests_properties("python: the package's tests (pytest)" PROPERTIES SKIP_REGULAR_EXPRESSION "skipped:"
                         LABELS python)
  endif()
  return()
endif()

set(TRYON_PYTHON_PACKAGE_DIR "${CMAKE_BINARY_DIR}/python/tryon")
pybind11_add_module(tryon_python MODULE src/tryon_module.cpp)
set_target_properties(tryon_python PROPERTIES OUTPUT_NAME _tryon LIBRARY_OUTPUT_DIRECTORY "${TRYON_PYTHON_PACKAGE_DIR}")
target_link_libraries(tryon_python PRIVATE
  tryon::io tryon::validate tryon::verify tryon::bind tryon::spatial tryon::rig tryon::reshape tryon::pipeline nlohmann_json::nlohmann_json
  TBB::tbb)
tryon_warnings(tryon_python)
# The pure-Python files, copied beside the module whenever they change.
set(TRYON_PYTHON_SOURCES tryon/__init__.py tryon/motion.py)
set(TRYON_PYTHON_COPIES "")
foreach(source ${TRYON_PYTHON_SOURCES})
  get_filename_component(name "${source}" NAME)
  add_custom_command(OUTPUT "${TRYON_PYTHON_PACKAGE_DIR}/${name}"
    COMMAND ${CMAKE_COMMAND} -E copy "${CMAKE_CURRENT_SOURCE_DIR}/${source}" "${TRYON_PYTHON_PACKAGE_DIR}/${name}"
    DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${source}")
  list(APPEND TRYON_PYTHON_COPIES "${TRYON_PYTHON_PACKAGE_DIR}/${name}")
endforeach()
add_custom_target(tryon_python_files ALL DEPENDS ${TRYON_PYTHON_COPIES} COMMENT "Python package in ${CMAKE_BINARY_DIR}/python")

# cmake --install: into the interpreter's site-packages (or under CMAKE_INSTALL_PREFIX with
# -DTRYON_PYTHON_INSTALL_DIR=...).
set(TRYON_PYTHON_INSTALL_DIR "${Python_SITEARCH}" CACHE PATH "Where cmake --install puts the Python package")
install(TARGETS tryon_python LIBRARY DESTINATION "${TRYON_PYTHON_INSTALL_DIR}/tryon")
install(FILES ${TRYON_PYTHON_SOURCES} DESTINATION "${TRYON_PYTHON_INSTALL_DIR}/tryon")

if(TRYON_BUILD_TESTS)
  add_test(NAME "python: the package's tests (pytest)"
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider "${CMAKE_CURRENT_SOURCE_DIR}/tests")
  set_tests_properties("python: the package's tests (pytest)" PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;TRYON_CLI=$<TARGET_FILE:tryon>;TRYON_DEFAULT_DATA_DIR=${TRYON_DATA_DIR}"
    SKIP_RETURN_CODE 77 LABELS python)
endif()
