// rollouts.csv, an evaluation's table of rollouts (one row per seed), written
// by eval as each rollout ends and read back by eval's resume and by the
// study's report. The format lives here once:
//   seed,success,steps,ik_failures,target_in_view
// with target_in_view empty where it was not measured (and absent in rows
// of versions before it was).
#pragma once

#include <cstdint>
#include <filesystem>
#include <limits>
#include <map>
#include <string>
#include <vector>

namespace lookat::data {

inline constexpr const char* kRolloutTableFile = "rollouts.csv";

/// One rollout's outcome.
struct RolloutOutcome {
  std::uint64_t seed = 0;
  bool success = false;
  int steps = 0;
  int ik_failures = 0;
  /// Policy frames at which the actor's camera had the task's target in view
  /// (sim::kTargetInViewFraction), over all its policy frames; NaN where no
  /// camera is seen through (and in rows written before it was measured).
  double target_in_view = std::numeric_limits<double>::quiet_NaN();
};

/// The header line, with its newline.
std::string rollout_table_header();
/// One row, with its newline; target_in_view written exactly (a resume reads it back).
std::string rollout_table_row(const RolloutOutcome& r);
/// \brief The complete, well-formed rows of a table in file order: a process
/// killed while writing leaves a torn last row (no newline), which is left
/// out, as is any row it cannot read. A missing file has no rows.
std::vector<RolloutOutcome> read_rollout_table(const std::filesystem::path& csv);
/// \brief Each complete row's success by seed (read_rollout_table's rows), for comparisons on the same seeds.
std::map<std::uint64_t, bool> read_success_by_seed(const std::filesystem::path& csv);

}  // namespace lookat::data
