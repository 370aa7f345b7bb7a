# The 3D viewer's script: viewer/viewer.js and three.js bundled by esbuild
# (npm packages esbuild and three in TRYON_NODE_TOOLS_DIR, installed by
# .ci/deps), embedded in the library as a string. Without them the library
# builds with an empty script and the pages say so.
set(TRYON_NODE_TOOLS_DIR "/opt/tryon-tools" CACHE PATH
    "npm prefix holding three, esbuild and puppeteer-core (npm install --prefix /opt/tryon-tools ..., see .ci/deps)")
set(esbuild "${TRYON_NODE_TOOLS_DIR}/node_modules/.bin/esbuild")
set(three "${TRYON_NODE_TOOLS_DIR}/node_modules/three/package.json")
if(EXISTS "${esbuild}" AND EXISTS "${three}")
  set(TRYON_VIEWER_BUILT ON CACHE INTERNAL "")
  set(viewer_cpp "${CMAKE_CURRENT_BINARY_DIR}/viewer_script.cpp")
  set(bundle "${CMAKE_CURRENT_BINARY_DIR}/viewer.bundle.js")
  add_custom_command(OUTPUT "${viewer_cpp}"
    COMMAND ${CMAKE_COMMAND} -E env "NODE_PATH=${TRYON_NODE_TOOLS_DIR}/node_modules"
            "${esbuild}" "${CMAKE_CURRENT_SOURCE_DIR}/viewer/viewer.js" --bundle --minify --format=iife
            --target=es2020 --legal-comments=none --log-level=warning "--outfile=${bundle}"
    COMMAND ${CMAKE_COMMAND} -DINPUT=${bundle} -DOUTPUT=${viewer_cpp} -P "${PROJECT_SOURCE_DIR}/cmake/EmbedViewerScript.cmake"
    DEPENDS viewer/viewer.js "${PROJECT_SOURCE_DIR}/cmake/EmbedViewerScript.cmake" "${three}"
            "${TRYON_NODE_TOOLS_DIR}/node_modules/esbuild/package.json"
    COMMENT "Bundling the report's 3D viewer (three.js, esbuild)"
    VERBATIM)
else()
  set(TRYON_VIEWER_BUILT OFF CACHE INTERNAL "")
  message(WARNING "esbuild or three.js not found in ${TRYON_NODE_TOOLS_DIR}: report.html will have no 3D viewer "
                  "(bash .ci/deps installs them)")
  # Its own file, so that a later configure with the tools bundles for real.
  set(viewer_cpp "${CMAKE_CURRENT_BINARY_DIR}/viewer_script_absent.cpp")
  file(WRITE "${viewer_cpp}.new"
    "#include \"tryon/report/viewer_script.h\"\nnamespace tryon::report {\n"
    "std::string_view viewer_script() { return {}; }\n}\n")
  file(COPY_FILE "${viewer_cpp}.new" "${viewer_cpp}" ONLY_IF_DIFFERENT)
endif()

tryon_module(NAME report
  SOURCES
    src/gltf_export.cpp
    src/html.cpp
    src/report_html.cpp
    src/animate_page.cpp
    src/page_format.cpp
    src/verify_page.cpp
    "${viewer_cpp}"
  PUBLIC_DEPS tryon::core nlohmann_json::nlohmann_json
  PRIVATE_DEPS TinyGLTF::TinyGLTF OpenSSL::Crypto)
