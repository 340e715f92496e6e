// The study's report: Table I, success versus epochs (Fig. 3), the frequency
// heatmaps and HFC table (Fig. 4) with rank correlations, wall times and the
// configuration, as REPORT.md with PNG plots beside it, summary.json, and a
// web page (analysis/pages.h).
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "robot/mjcf.h"
#include "spaces/spaces.h"

namespace lookat::analysis {

struct EvalPoint {
  int epoch = 0;
  int episodes = 0;
  double success = 0, ci_low = 0, ci_high = 0;
  double duration_mean = 0, duration_std = 0;  ///< steps, successful rollouts only; std: the sample SD
  double success_paper_limit = NAN;            ///< successes within the paper's 500 steps, over all rollouts
  double target_in_view = NAN;                 ///< policy frames with the target in the ego view (eval's visible_fraction)
  std::map<std::uint64_t, bool> outcomes;      ///< each rollout's success by seed (rollouts.csv), for paired comparisons
};

/// A rollout video of a cell's test evaluation, with what its row says.
struct RolloutVideo {
  std::string path;  ///< relative to the study's folder
  std::uint64_t seed = 0;
  bool success = false;
  int steps = 0;                                               ///< control steps
  double target_in_view = std::numeric_limits<double>::quiet_NaN();  ///< share of its policy frames
};

/// The last checkpoint evaluated with the viewpoint arm held after some seconds.
struct HeldViewpoint {
  double hold_after_s = 0;
  EvalPoint eval;
};

/// The chosen checkpoint on the test seeds with one thing changed (the
/// study's ablations besides the held viewpoint): "black_image",
/// "other_image" (another rollout's image at the same step), "expert_viewpoint".
struct AblatedEval {
  std::string name;
  EvalPoint eval;
};

/// A further training run of a cell (the next policy seed), as far as it is evaluated.
struct TrainingRun {
  int training_seed = 0;
  std::optional<EvalPoint> chosen, test;  ///< as CellResult's
};

/// Test success over a cell's training runs that have a test evaluation.
struct SeedSpread {
  int runs = 0;
  double mean = 0, min = 0, max = 0;  ///< over the runs' success rates
  int successes = 0, episodes = 0;    ///< pooled over the runs
  double pooled = 0, pooled_low = 0, pooled_high = 0;  ///< pooled rate and its Wilson 95 % interval
};

struct CellResult {
  std::string space;
  int dim = 0;
  double hfc = 0;
  /// The learning curve, ascending epochs: on the validation seeds where the
  /// study has them, else on the test seeds.
  std::vector<EvalPoint> evals;
  /// What the study chose on: the validation evaluation of the chosen
  /// checkpoint (chosen_epoch), or without validation seeds the test
  /// evaluation of the last; empty until the curve is complete.
  std::optional<EvalPoint> chosen;
  std::optional<EvalPoint> test;  ///< the chosen checkpoint on the test seeds: Table I's row
  /// Its training runs with the next policy seeds (the first run is the
  /// fields above), each with its own chosen checkpoint.
  std::vector<TrainingRun> further_runs;
  std::string video;             ///< a rollout video, relative to the report
  std::vector<RolloutVideo> videos;  ///< every video of its test evaluation, in seed order
  std::string run;               ///< its (first) run's folder, relative to the study's; empty: unknown
  std::vector<HeldViewpoint> held;  ///< the viewpoint ablation, ascending hold_after_s
  std::vector<AblatedEval> ablated;  ///< the other ablations, in the config's order
  std::string policy;            ///< the exported policy, relative to the repository (or the report); empty: none
  /// The exported policy's own evaluation where it is not the evaluated run
  /// (retrained without reproducing it); empty: it is the cell's run.
  std::optional<EvalPoint> policy_eval;
  std::string camera{robot::mjcf::kEgoCamera};  ///< where its images come from (a sim::view_name())
  std::string rotation_frame{spaces::kDefaultRotationFrameName};  ///< the frame of its space's rotations
};

struct TaskResult {
  std::string task;
  int epochs = 0, demos = 0;
  std::string heatmap;           ///< relative to the report
  std::vector<CellResult> cells;
  double first_view_s = NAN;     ///< T of the viewpoint ablation: when the demonstrator's camera first rests
};

/// Which seeds did what in a study.
struct StudySeeds {
  std::int64_t collection = 0;     ///< the expert's first attempt (failed attempts are skipped); -1: one's own data only
  std::int64_t validation = 0;     ///< first validation seed
  int validation_rollouts = 0;     ///< per checkpoint; 0: no validation seeds
  std::int64_t test = 0;           ///< first test seed
  int test_rollouts = 0;           ///< once per cell
  bool validated() const { return validation_rollouts > 0; }
};

struct StudyReport {
  std::string title;
  std::string status;            ///< empty when finished, else what is still to run
  std::string setup;             ///< one paragraph: observation mode, preset, sizes
  std::vector<TaskResult> tasks;
  StudySeeds seeds;
  std::vector<std::pair<std::string, double>> timings;  ///< stage, wall seconds
  std::string obs;               ///< the observation mode's name
  std::string config_yaml;
  std::string config_json;       ///< the same configuration as a JSON object
  std::string rerun;             ///< the command that reproduces the study
  std::string provenance;        ///< which binary on which CPU produced the stages (study/binary.h)
};

/// \brief The paper's success rate for a simulated task and space (its Table I:
/// pick-and-place after 200 epochs, microwave after 10, image observations);
/// NaN for a task the paper does not report.
double paper_success(const std::string& task, const std::string& space);

/// \brief Table I as aligned plain text (for the terminal).
std::string table_one_text(const StudyReport& report);

/// \brief The checkpoint a cell reports, from its validation curve: the epoch
/// of the highest success, ties to the later epoch (trained longer); 0 for an
/// empty curve.
int chosen_epoch(const std::vector<EvalPoint>& validation);

/// \brief The spread of a cell's test success over its training runs (the
/// first and each further one with a test evaluation); empty for a cell
/// trained once.
std::optional<SeedSpread> seed_spread(const CellResult& cell);

/// \brief The best cell of a task, on what the study chose on (CellResult::
/// chosen): the highest success, ties to the shorter mean duration; null
/// while no cell has its chosen point.
const CellResult* best_cell(const TaskResult& task);

/// \brief Writes REPORT.md, summary.json and success_<task>.png into dir
/// (replacing them). summary.json: {"config", "seeds": {"collection",
/// "validation": null or {"first", "rollouts"}, "test": {"first", "rollouts"}},
/// "cells": [{"task", "space", "obs", "epochs", "chosen_epoch", "validation":
/// null or {"episodes", "success_rate", "success_ci95"}, and on the test seeds
/// "episodes", "success_rate", "success_ci95", "success_rate_within_paper_limit",
/// "success_within_paper_limit_ci95" (Wilson; null without the count),
/// "duration_mean_steps", "viewpoint_ablation": [{"hold_after_s",
/// "success_rate"}], "policy", "policy_evaluation": null or {"episodes",
/// "success_rate", "success_ci95"}, "ablations": {name: {"episodes",
/// "success_rate", "success_ci95", "difference", "difference_ci95",
/// "paired_seeds"}}}], "claims", "provenance"}, one cell per cell with its test
/// evaluation; and the web page report/ (analysis/pages.h).
std::filesystem::path write_report(const std::filesystem::path& dir, const StudyReport& report);

}  // namespace lookat::analysis
