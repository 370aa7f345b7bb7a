// tryon report-html: report.html from a report.json (docs/report.md).
#include "cli_common.h"

#include "tryon/batch/manifest.h"
#include "tryon/batch/report.h"
#include "tryon/core/atomic_file.h"
#include "tryon/core/errors.h"
#include "tryon/core/json_file.h"
#include "tryon/report/animate_page.h"
#include "tryon/report/report_html.h"

#include <filesystem>
#include <memory>

namespace tryon::app {

namespace {
namespace fs = std::filesystem;

struct ReportCliOptions {
  std::string json_path, out;
  bool no_embed = false;
};

int run_report_html(const ReportCliOptions& o, const GlobalOptions& global) {
  const fs::path out = o.out.empty() ? fs::path(o.json_path).replace_extension(".html") : fs::path(o.out);
  PathChecks().input("REPORT", o.json_path).output("-o", out.string(), {"html", "htm"}).check();
  const nlohmann::json report = read_json_file(o.json_path);
  if (!report.is_object()) throw InvalidInput(o.json_path + ": expected a JSON object");
  // Pictures (and viewer.bin) named in the report are looked up beside the JSON file.
  const std::string folder = fs::path(o.json_path).parent_path().string();
  const std::string format = report.contains("format") && report["format"].is_string() ? report["format"].get<std::string>() : "";
  std::string html;
  if (format == "tryon-batch-report") {
    // A batch report's page is made from its run folder (plan, results, pictures).
    if (o.no_embed) throw InvalidInput(o.json_path + ": a batch report's page always embeds its pictures (drop --no-embed)");
    const std::string run_dir = folder.empty() ? "." : folder;
    // The page comes from the run folder: the report must be that folder's.
    const batch::Plan plan = batch::read_plan(run_dir);
    if (!report.contains("manifest_sha256") || report["manifest_sha256"] != plan.manifest_sha256)
      throw InvalidInput(o.json_path + ": a batch report of another plan than the one in " + run_dir +
                         " (manifest_sha256 differs): run tryon batch report on the run folder it belongs to");
    html = batch::batch_report_html(run_dir);
  } else if (format.empty() || format == "tryon-verify-report" || report::is_animate_report(report)) {
    html = report::report_html(report, o.no_embed ? report::ImageLoader{}
                                                  : report::image_loader_from_folder(folder.empty() ? "." : folder));
  } else {
    throw InvalidInput(o.json_path + ": a '" + format +
                       "' file, not a report (report-html reads the report.json of tryon animate or demo, "
                       "tryon verify --report or tryon batch report)");
  }
  write_file_atomically(out, [&](std::ostream& s) { s << html; });
  log_info(global, "wrote " + out.string());
  return 0;
}

}  // namespace

Subcommand register_report_html(CLI::App& app, const GlobalOptions& global) {
  auto o = std::make_shared<ReportCliOptions>();
  CLI::App* cmd = app.add_subcommand("report-html", "Build the self-contained report.html from a report.json of "
                                                    "tryon animate or demo (banner, events, 3D viewer), tryon verify "
                                                    "--report, or tryon batch report (from its run folder); pictures "
                                                    "and viewer.bin beside the JSON are embedded");
  cmd->add_option("report", o->json_path, "report.json")->required();
  cmd->add_option("-o,--out", o->out, "Output page (default: the JSON's name with .html)");
  cmd->add_flag("--no-embed", o->no_embed, "Link the pictures instead of embedding them");
  return {cmd, [o, &global]() { return run_report_html(*o, global); }};
}

}  // namespace tryon::app
