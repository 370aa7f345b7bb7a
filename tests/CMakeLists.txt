include(Catch)

add_executable(tryon_tests
  support/main.cpp
  support/test_support.cpp
  support/file_animation.cpp
  core/mesh_test.cpp
  core/geometry_test.cpp
  core/atomic_file_test.cpp
  core/shared_cache_test.cpp
  core/binary_file_test.cpp
  core/json_file_test.cpp
  core/checksum_test.cpp
  core/embree_scene_test.cpp
  core/junit_test.cpp
  validate/cgal_reference_test.cpp
  io/obj_test.cpp
  io/assimp_test.cpp
  io/assimp_skin_test.cpp
  io/mesh_io_test.cpp
  io/off_stl_test.cpp
  io/mhclo_test.cpp
  validate/mesh_report_test.cpp
  validate/intersections_test.cpp
  validate/repair_test.cpp
  verify/point_in_mesh_test.cpp
  verify/frame_verifier_test.cpp
  verify/ccd_test.cpp
  verify/continuous_verifier_test.cpp
  motion/motion_test_support.cpp
  motion/rotation_test.cpp
  motion/bvh_test.cpp
  motion/kinematics_test.cpp
  motion/skeleton_test.cpp
  motion/joint_mapping_test.cpp
  motion/conventions_test.cpp
  motion/retarget_test.cpp
  motion/makehuman_pose_test.cpp
  motion/procedural_walk_test.cpp
  apps/motion_cli_test.cpp
  spatial/nearest_triangles_test.cpp
  bind/garment_binding_test.cpp
  apps/cli_test.cpp
  apps/verify_cli_test.cpp
  apps/input_checks_cli_test.cpp
  apps/bind_cli_test.cpp
  body/measure_test.cpp
  body/mannequin_test.cpp
  body/garment_test.cpp
  body/population_test.cpp
  apps/generate_cli_test.cpp
  apps/render_cli_test.cpp
  render/image_test.cpp
  render/renderer_test.cpp
  render/video_test.cpp
  render/annotate_test.cpp
  report/animation_fixture.cpp
  core/sha256_test.cpp
  report/gltf_export_test.cpp
  report/html_test.cpp
  report/report_html_test.cpp
  report/animate_page_test.cpp
  report/verify_page_test.cpp
  pipeline/pipeline_config_test.cpp
  pipeline/animate_test.cpp
  pipeline/viewer_track_test.cpp
  pipeline/glb_body_contact_test.cpp
  pipeline/avatar_test.cpp
  contact/contact_test.cpp
  pipeline/violation_picture_test.cpp
  report/report_checks.cpp
  rig/bone_heat_test.cpp
  rig/skinning_test.cpp
  rig/skin_weights_io_test.cpp
  apps/rig_cli_test.cpp
  rig/embed_skeleton_test.cpp
  reshape/reshape_measure_test.cpp
  reshape/makehuman_test.cpp
  reshape/feasibility_test.cpp
  reshape/shape_model_test.cpp
  reshape/anthropometry_test.cpp
  apps/reshape_cli_test.cpp
  refit/refit_garment_test.cpp
  apps/refit_cli_test.cpp
  batch/batch_test_support.cpp
  batch/job_test.cpp
  batch/manifest_test.cpp
  batch/runner_test.cpp
  batch/integrity_test.cpp
  batch/template_cache_test.cpp
  batch/report_test.cpp
  batch/slurm_test.cpp
  batch/rest_pose_job_test.cpp
  batch/animate_job_test.cpp
  apps/batch_cli_test.cpp
  fuzz/fuzz_entries.cpp
  fuzz/regression_test.cpp)
target_include_directories(tryon_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tryon_tests PRIVATE
  Catch2::Catch2 TBB::tbb nlohmann_json::nlohmann_json TinyGLTF::TinyGLTF tryon_assimp ZLIB::ZLIB CGAL::CGAL
  tryon::io tryon::validate tryon::verify tryon::bind tryon::motion tryon::body tryon::reshape
  tryon::rig tryon::refit tryon::contact tryon::render tryon::report tryon::pipeline tryon::batch)

# The Khronos glTF validator (npm package gltf-validator, installed by .ci/deps)
# run with Node.js; the environment variables TRYON_NODE and
# TRYON_GLTF_VALIDATOR override these at run time.
find_program(TRYON_NODE_EXECUTABLE node)
set(TRYON_GLTF_VALIDATOR_DIR "/opt/tryon-tools/node_modules/gltf-validator" CACHE PATH
    "Folder of the npm package gltf-validator (npm install --prefix /opt/tryon-tools gltf-validator)")
target_compile_definitions(tryon_tests PRIVATE
  TRYON_DEFAULT_DATA_DIR="${TRYON_DATA_DIR}"
  TRYON_CLI_PATH="$<TARGET_FILE:tryon>"
  TRYON_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  TRYON_NODE_PATH="$<$<BOOL:${TRYON_NODE_EXECUTABLE}>:${TRYON_NODE_EXECUTABLE}>"
  TRYON_GLTF_VALIDATOR_DIR="${TRYON_GLTF_VALIDATOR_DIR}"
  TRYON_QUICK_DEMO_FIXTURE="${CMAKE_CURRENT_BINARY_DIR}/fixtures/quick_demo")
add_dependencies(tryon_tests tryon)
tryon_warnings(tryon_tests)

# One ctest test per TEST_CASE, so a failure names the case. `-w NoTests`
# makes a name that matches no test case fail instead of passing silently.
# A case that skips (test::skip_test) makes the process exit with 77, which
# ctest shows as skipped rather than passed.
catch_discover_tests(tryon_tests
  EXTRA_ARGS -w NoTests
  PROPERTIES ENVIRONMENT "TRYON_CLI=$<TARGET_FILE:tryon>" SKIP_RETURN_CODE 77)

# One label per module, the folder of the test's source file
# (`ctest -L verify`): label_tests.cmake, run after each build of the tests,
# asks the executable which test cases each module's files hold.
get_target_property(tryon_test_sources tryon_tests SOURCES)
foreach(source IN LISTS tryon_test_sources)
  get_filename_component(folder "${source}" DIRECTORY)
  get_filename_component(stem "${source}" NAME_WE)
  if(folder STREQUAL "support" OR folder STREQUAL "")
    continue()
  endif()
  # Catch's file-name tag is the name without its folder: two test files
  # of one name would label each other's tests.
  if(DEFINED "tryon_test_folder_of_${stem}" AND NOT "${tryon_test_folder_of_${stem}}" STREQUAL "${folder}")
    message(FATAL_ERROR "tests/${folder}/${stem} and tests/${tryon_test_folder_of_${stem}}/${stem}: "
                        "test files need distinct names (their module labels come from Catch's file-name tags)")
  endif()
  set("tryon_test_folder_of_${stem}" "${folder}")
  list(APPEND tryon_test_module_names "${folder}")
  list(APPEND "tryon_test_stems_${folder}" "${stem}")
endforeach()
list(REMOVE_DUPLICATES tryon_test_module_names)
set(tryon_test_modules "")
foreach(module IN LISTS tryon_test_module_names)
  string(REPLACE ";" "," stems "${tryon_test_stems_${module}}")
  if(tryon_test_modules)
    string(APPEND tryon_test_modules "|")
  endif()
  string(APPEND tryon_test_modules "${module}=${stems}")
endforeach()
set(tryon_test_labels "${CMAKE_CURRENT_BINARY_DIR}/tryon_tests_labels.cmake")
add_custom_command(TARGET tryon_tests POST_BUILD
  COMMAND "${CMAKE_COMMAND}" -D "TEST_EXECUTABLE=$<TARGET_FILE:tryon_tests>" -D "OUTPUT=${tryon_test_labels}"
          -D "MODULES=${tryon_test_modules}" -D "FIXTURES=quick_demo"
          -P "${CMAKE_CURRENT_SOURCE_DIR}/label_tests.cmake"
  VERBATIM)

# Fixtures made once per ctest run (issue 26), for the cases tagged with
# their name (label_tests.cmake gives those FIXTURES_REQUIRED): the quick
# demo's output folder (test::quick_demo_output()), marked complete by a
# `.complete` file written after the demo succeeded.
set(tryon_quick_demo_fixture "${CMAKE_CURRENT_BINARY_DIR}/fixtures/quick_demo")
add_test(NAME "fixture: the quick demo, run once for the tests that read it"
         COMMAND bash -c "rm -rf \"$1\" && \"$0\" --quiet demo --quick --out \"$1\" && touch \"$1/.complete\""
                 "$<TARGET_FILE:tryon>" "${tryon_quick_demo_fixture}")
set_tests_properties("fixture: the quick demo, run once for the tests that read it" PROPERTIES
  FIXTURES_SETUP quick_demo LABELS pipeline)
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${tryon_test_labels}")

# The BVH libFuzzer target (clang-14), run for a bounded time by ctest; the
# fuzz build of every reader is tests/fuzz/run_fuzzers.sh.
add_subdirectory(fuzz)

# report.html in a real browser (issue 22): headless Chromium driven by
# puppeteer-core (both installed by .ci/deps), on the quick demo's page.
add_test(NAME "report: report.html in headless Chromium (viewer, clicks, layout)"
         COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/report/browser/run_report_page_test.sh" "$<TARGET_FILE:tryon>"
                 "${TRYON_NODE_TOOLS_DIR}" "${CMAKE_CURRENT_BINARY_DIR}/report_page" "${tryon_quick_demo_fixture}")
set_tests_properties("report: report.html in headless Chromium (viewer, clicks, layout)" PROPERTIES
  SKIP_RETURN_CODE 77 TIMEOUT 300 LABELS report FIXTURES_REQUIRED quick_demo)
add_test(NAME "report: the batch report.html in headless Chromium (embedded pictures, links, filter, sort, layout)"
         COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/report/browser/run_batch_page_test.sh" "$<TARGET_FILE:tryon>"
                 "${TRYON_NODE_TOOLS_DIR}" "${PROJECT_SOURCE_DIR}" "${CMAKE_CURRENT_BINARY_DIR}/batch_page")
set_tests_properties("report: the batch report.html in headless Chromium (embedded pictures, links, filter, sort, layout)"
  PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 LABELS report)

# install(EXPORT) (issue 26): a fresh `cmake --install`, and a project of
# its own that finds it with find_package(tryon) and links tryon::verify.
add_test(NAME "install: another CMake project builds against an installed tryon with find_package(tryon)"
         COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.sh" "${CMAKE_BINARY_DIR}"
                 "${CMAKE_CURRENT_BINARY_DIR}/install_test")
set_tests_properties("install: another CMake project builds against an installed tryon with find_package(tryon)"
  PROPERTIES TIMEOUT 600 LABELS install)
