// The tryon command line: one program, one subcommand per pipeline step.
// Exit codes (tryon/core/exit_codes.h): 0 success, 1 bad input (unreadable
// or malformed file, invalid value), 2 internal error; the commands that
// judge add 3 (violation), 4 (batch: failed jobs) and 5 (undecided).
#include "cli_common.h"

#include "tryon/core/errors.h"
#include "tryon/core/exit_codes.h"

#include <iostream>
#include <optional>

namespace {

// "tryon foo" or "tryon batch foo": the first word that is neither an option
// nor a subcommand of the level it appears at. Options of the main program
// and of the command groups (motion, batch) take no values, so every word
// there must be a subcommand.
std::optional<std::string> unknown_subcommand(const CLI::App& app, int argc, char** argv) {
  const CLI::App* level = &app;
  std::string path = "tryon";
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    if (word == "--") break;
    if (!word.empty() && word[0] == '-') continue;
    const auto subcommands = level->get_subcommands([](const CLI::App* s) { return !s->get_name().empty(); });
    if (subcommands.empty()) break;  // the command's own arguments
    const CLI::App* next = nullptr;
    for (const CLI::App* s : subcommands)
      if (!s->get_name().empty() && s->check_name(word)) next = s;  // option groups have no name
    if (!next) {
      std::string names;
      for (const CLI::App* s : subcommands)
        if (!s->get_group().empty()) names += (names.empty() ? "" : ", ") + s->get_name();
      return "unknown subcommand '" + word + "' of " + path + " (" + names + "; `" + path + " --help` says more)";
    }
    level = next;
    path += " " + word;
  }
  return std::nullopt;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace tryon::app;
  namespace exit_code = tryon::exit_code;
  CLI::App app{"tryon: virtual try-on geometry (reshape, rig, refit, coat-to-mesh binding, motion, verification)"};
  app.require_subcommand(1);
  // Options a subcommand does not know go to the main program: -q works
  // before and after the subcommand (inherited by every subcommand).
  app.fallthrough();
  GlobalOptions global;
  app.add_flag("-q,--quiet", global.quiet, "No progress messages on stderr");
  app.set_version_flag("--version", "tryon 0.1.0");
  std::vector<Subcommand> subcommands = {register_info(app, global), register_convert(app, global),
                                         register_motion(app, global), register_retarget(app, global),
                                         register_verify(app, global), register_mhclo_place(app, global),
                                         register_bind(app, global), register_deform(app, global),
                                         register_generate(app, global), register_population(app, global),
                                         register_rig(app, global), register_pose(app, global),
                                         register_render(app, global), register_report_html(app, global),
                                         register_train_model(app, global), register_reshape(app, global),
                                         register_measure(app, global), register_refit(app, global),
                                         register_animate(app, global),
                                         register_demo(app, global), register_batch(app, global)};
  if (const auto unknown = unknown_subcommand(app, argc, argv)) {
    std::cerr << "tryon: error: " << *unknown << std::endl;
    return exit_code::kBadInput;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    std::cerr << "tryon: error: " << e.what() << " (--help lists the options)" << std::endl;
    return exit_code::kBadInput;
  }
  try {
    for (const Subcommand& s : subcommands)
      if (s.cli->parsed()) return s.run();
    return exit_code::kBadInput;
  } catch (const std::exception& e) {
    std::cerr << "tryon: error: " << e.what() << std::endl;
    return tryon::is_bad_input(e) ? exit_code::kBadInput : exit_code::kInternalError;
  }
}
