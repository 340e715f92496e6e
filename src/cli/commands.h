// The lookat program's subcommands. Each add_* registers one subcommand on the
// app and, when that subcommand is chosen, sets `action` to the work to run.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace lookat::cli {

using Action = std::function<int()>;

void add_spaces_command(CLI::App& app, Action& action);
void add_fk_command(CLI::App& app, Action& action);
void add_ik_command(CLI::App& app, Action& action);
void add_bench_ik_command(CLI::App& bench, Action& action);
void add_bench_sim_command(CLI::App& bench, Action& action);
void add_bench_env_command(CLI::App& bench, Action& action);
void add_bench_policy_command(CLI::App& bench, Action& action);
void add_mjcf_command(CLI::App& app, Action& action);
void add_data_commands(CLI::App& app, Action& action);  ///< collect, inspect, video
void add_train_command(CLI::App& app, Action& action);
void add_eval_command(CLI::App& app, Action& action);
void add_compare_command(CLI::App& app, Action& action);  ///< two evaluations' paired difference
void add_export_command(CLI::App& app, Action& action);
void add_freq_command(CLI::App& app, Action& action);
void add_visibility_command(CLI::App& app, Action& action);
void add_teleop_command(CLI::App& app, Action& action);
void add_view_command(CLI::App& app, Action& action);
void add_browse_command(CLI::App& app, Action& action);
void add_study_commands(CLI::App& app, Action& action);  ///< study, demo
/// \brief Every subcommand above, and `bench` with its own, on the program's app.
void add_all_commands(CLI::App& app, Action& action);

/// \brief Names for a help text: "a|b|c".
std::string choices(const std::vector<std::string>& names);

/// "all" or a comma-separated list of space names, checked.
std::vector<std::string> parse_space_list(const std::string& text);

/// \brief An option that takes a seed: an integer in [0, sim::kMaxSeed],
/// anything else refused with the range. `seed` keeps its value as the default.
CLI::Option* add_seed_option(CLI::App* cmd, const std::string& name, std::uint64_t& seed, const std::string& help);

}  // namespace lookat::cli
