#pragma once
// The 3D viewer of report.html: modules/report/viewer/viewer.js bundled with
// three.js (npm, pinned in .ci/deps) by esbuild when the project is built.
#include <string_view>

namespace tryon::report {

/// The bundled script, or an empty view when esbuild or three.js was not
/// found at build time (the page then says that it has no 3D view).
std::string_view viewer_script();

}  // namespace tryon::report
