// What the study reads back from its children's files: a run's per-epoch
// metrics, the last line of a log, an evaluation's summary, and whether a
// retrained run repeats the recorded one.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "analysis/report.h"

namespace lookat::study {

/// \brief How far a retrained cell's epoch losses may stray from the recorded
/// ones, relative: the same binary on the same CPU repeats them to the bit;
/// more than this is another run.
inline constexpr double kRetrainLossTolerance = 1e-6;

/// \brief The whole file as text ("" when it cannot be read).
std::string read_text(const std::filesystem::path& path);
/// \brief Its lines (0 for a missing file): how far a child has got.
long count_lines(const std::filesystem::path& path);
/// \brief One field of every line of a run's metrics.jsonl, in epoch order.
std::vector<double> per_epoch(const std::filesystem::path& metrics, const std::string& field);
/// \brief The training time of the epochs a run's metrics.jsonl records (0 without one).
double seconds_trained(const std::filesystem::path& metrics);
/// \brief The last non-empty line, after a progress bar's last \r.
std::string last_line(const std::filesystem::path& path);
/// \brief One evaluation's summary.json as the report reads it, with each
/// rollout's outcome from the rollouts.csv beside it.
analysis::EvalPoint eval_point(const std::filesystem::path& summary);
/// \brief The videos of an evaluation (its videos/seed_N.mp4), in seed order,
/// each with its rollouts.csv row; paths relative to `study`.
std::vector<analysis::RolloutVideo> rollout_videos(const std::filesystem::path& summary,
                                                   const std::filesystem::path& study);
/// \brief How a retrain's epoch losses differ from the recorded run's; empty:
/// they agree, epoch by epoch, within kRetrainLossTolerance.
std::string loss_difference(const std::vector<double>& recorded, const std::vector<double>& again);

}  // namespace lookat::study
