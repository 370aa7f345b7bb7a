#pragma once
// What every subcommand shares: how a mesh argument is read (--group, --scale),
// logging to stderr, and the JSON form of reports.
#include "tryon/core/mesh.h"
#include "tryon/io/mesh_io.h"
#include "tryon/validate/mesh_report.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <functional>
#include <string>
#include <vector>

namespace tryon::app {

// ------------------------------------------------------------ numbers
// Range checks for numeric options that refuse NaN and infinity (CLI11's own
// PositiveNumber lets "nan" through) and say the rule in words:
// "--scale: must be a finite number > 0, got 'nan'".
CLI::Validator number_above(double lo);             ///< x > lo
CLI::Validator number_at_least(double lo);          ///< x >= lo
CLI::Validator number_in(double lo, double hi);     ///< lo <= x <= hi
CLI::Validator number_above_at_most(double lo, double hi);  ///< lo < x <= hi

/// The options of a mesh input, added the same way to every subcommand.
struct MeshInputOptions {
  std::vector<std::string> groups;
  double scale = 1.0;

  void add_to(CLI::App& cmd);
  io::MeshReadOptions read_options() const;
};

/// A body and a garment read together: --body-scale and --garment-scale for
/// one of them, and --scale for both (verify, bind, refit) or, where it has
/// always meant that (animate), for the body alone.
struct PairScaleOptions {
  double scale = 1.0;
  double body_scale = 0;     // 0: --scale
  double garment_scale = 0;  // 0: --scale, or 1 when --scale is the body's alone
  bool scale_is_body_only = false;

  void add_to(CLI::App& cmd, const std::string& body_name = "body", bool scale_is_body_only = false);
  double body() const { return body_scale > 0 ? body_scale : scale; }
  double garment() const { return garment_scale > 0 ? garment_scale : scale_is_body_only ? 1.0 : scale; }
};

// ------------------------------------------------------------ paths
/// The files and folders a command reads and writes, checked before any
/// work: inputs exist (and are files, or folders), outputs can be written
/// (their folder exists, they are not folders, their extension is one the
/// writer knows) and no output is one of the inputs or another output, also
/// not through a link. Each failure is an InvalidInput naming the option.
class PathChecks {
 public:
  /// An input file (empty: not given, nothing to check).
  PathChecks& input(const std::string& option, const std::string& path);
  /// An input folder.
  PathChecks& input_folder(const std::string& option, const std::string& path);
  /// An input file or folder (whichever exists).
  PathChecks& input_file_or_folder(const std::string& option, const std::string& path);
  /// An output file; `extensions` (lower case, no dot) lists what the writer
  /// can write, empty for any.
  PathChecks& output(const std::string& option, const std::string& path, std::vector<std::string> extensions = {});
  /// An output folder (created if missing): not an existing file, and its
  /// nearest existing ancestor is a folder.
  PathChecks& output_folder(const std::string& option, const std::string& path);
  /// A file the command will write inside an output folder (checked
  /// against the inputs only; the folder may not exist yet).
  PathChecks& written(const std::string& option, const std::string& path);
  /// Outputs against inputs and against each other.
  void check() const;

 private:
  struct Entry {
    std::string option, path;
  };
  std::vector<Entry> inputs_, outputs_, written_;
};

/// The extensions io::write_mesh writes.
const std::vector<std::string>& mesh_output_extensions();

/// Says (on stderr) when a body's height (its bounding box along y) lies
/// outside 0.5-2.6 m: legal, but almost always a unit mistake (MakeHuman's
/// base.obj without --scale 0.1 is a 16.66 m person).
void warn_if_implausible_body_height(const TriangleMesh& body, const std::string& name);

/// Global flags (on the main app, before or after the subcommand: every
/// subcommand falls through to the main app for options it does not know).
struct GlobalOptions {
  bool quiet = false;
};

/// Progress and notes go to stderr (stdout carries the results, e.g. --json).
void log_info(const GlobalOptions& global, const std::string& message);
void log_warning(const std::string& message);

nlohmann::json read_info_to_json(const io::MeshReadInfo& info);

/// A subcommand and the function that runs it once the command line is parsed
/// (run outside CLI11's parser, so exceptions and exit codes stay ours).
struct Subcommand {
  CLI::App* cli;
  std::function<int()> run;
};

Subcommand register_info(CLI::App& app, const GlobalOptions& global);
Subcommand register_convert(CLI::App& app, const GlobalOptions& global);
Subcommand register_motion(CLI::App& app, const GlobalOptions& global);
Subcommand register_retarget(CLI::App& app, const GlobalOptions& global);
Subcommand register_verify(CLI::App& app, const GlobalOptions& global);
Subcommand register_mhclo_place(CLI::App& app, const GlobalOptions& global);
Subcommand register_bind(CLI::App& app, const GlobalOptions& global);
Subcommand register_deform(CLI::App& app, const GlobalOptions& global);
Subcommand register_generate(CLI::App& app, const GlobalOptions& global);
Subcommand register_population(CLI::App& app, const GlobalOptions& global);
Subcommand register_rig(CLI::App& app, const GlobalOptions& global);
Subcommand register_pose(CLI::App& app, const GlobalOptions& global);
Subcommand register_render(CLI::App& app, const GlobalOptions& global);
Subcommand register_report_html(CLI::App& app, const GlobalOptions& global);
Subcommand register_animate(CLI::App& app, const GlobalOptions& global);
Subcommand register_demo(CLI::App& app, const GlobalOptions& global);
Subcommand register_train_model(CLI::App& app, const GlobalOptions& global);
Subcommand register_reshape(CLI::App& app, const GlobalOptions& global);
Subcommand register_measure(CLI::App& app, const GlobalOptions& global);
Subcommand register_refit(CLI::App& app, const GlobalOptions& global);
Subcommand register_batch(CLI::App& app, const GlobalOptions& global);

}  // namespace tryon::app
