#include <csignal>
#include <exception>
#include <filesystem>
#include <iostream>
#include <string>

#include "cli/commands.h"

int main(int argc, char** argv) {
  // A closed pipe (ffmpeg that stopped, `lookat ik | head`) is a write error to report, not a silent death.
  std::signal(SIGPIPE, SIG_IGN);
  using namespace lookat::cli;
  CLI::App app{
      "lookat: learn simultaneous viewpoint selection and manipulation with a dual-arm robot,\n"
      "a diffusion policy and Look-At IK. Run 'lookat <command> --help' for each command.",
      "lookat"};
  app.set_version_flag("--version", LOOKAT_VERSION);
  app.require_subcommand(1, 1);
  Action action;
  add_all_commands(app, action);
  // Name an unknown command instead of CLI11's "A subcommand is required".
  if (argc > 1 && argv[1][0] != '-' && app.get_subcommands([&](CLI::App* sub) { return sub->get_name() == argv[1]; }).empty()) {
    std::string names;
    for (const CLI::App* sub : app.get_subcommands({})) names += (names.empty() ? "" : ", ") + sub->get_name();
    std::cerr << "lookat: error: unknown command '" << argv[1] << "'; commands are " << names << "\n";
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    std::cerr << "lookat: error: " << e.what() << " (see --help)\n";
    return 2;
  }
  try {
    return action ? action() : 0;
  } catch (const std::filesystem::filesystem_error& e) {
    std::cerr << "lookat: error: " << e.path1().string() << ": " << e.code().message()
              << " (check that the path's folders exist, are folders and are writable)\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "lookat: error: " << e.what() << "\n";
    return 1;
  }
}
