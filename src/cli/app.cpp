// Every subcommand of the lookat program, registered in one place: main()
// and the tests (which ask each for its help) take the list from here.
#include "cli/commands.h"

namespace lookat::cli {

void add_all_commands(CLI::App& app, Action& action) {
  add_spaces_command(app, action);
  add_fk_command(app, action);
  add_ik_command(app, action);
  add_data_commands(app, action);
  add_train_command(app, action);
  add_eval_command(app, action);
  add_compare_command(app, action);
  add_export_command(app, action);
  add_freq_command(app, action);
  add_visibility_command(app, action);
  add_teleop_command(app, action);
  add_view_command(app, action);
  add_browse_command(app, action);
  add_study_commands(app, action);
  add_mjcf_command(app, action);
  auto* bench = app.add_subcommand("bench", "Benchmarks (JSON with --json); run them on a quiet machine");
  bench->require_subcommand(1, 1);
  add_bench_ik_command(*bench, action);
  add_bench_sim_command(*bench, action);
  add_bench_env_command(*bench, action);
  add_bench_policy_command(*bench, action);
}

}  // namespace lookat::cli
