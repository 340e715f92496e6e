// The study's report: Table I, success versus epochs (Fig. 3), the frequency
// heatmaps and HFC table (Fig. 4) with rank correlations, wall times and the
// configuration, as REPORT.md with PNG plots beside it.
#pragma once

#include <cmath>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "robot/mjcf.h"

namespace lookat::analysis {

struct EvalPoint {
  int epoch = 0;
  int episodes = 0;
  double success = 0, ci_low = 0, ci_high = 0;
  double duration_mean = 0, duration_std = 0;  ///< steps, successful rollouts only
  double success_paper_limit = NAN;            ///< successes within the paper's 500 steps, over all rollouts
  double target_in_view = NAN;                 ///< policy frames with the target in the ego view (eval's visible_fraction)
};

/// The last checkpoint evaluated with the viewpoint arm held after some seconds.
struct HeldViewpoint {
  double hold_after_s = 0;
  EvalPoint eval;
};

struct CellResult {
  std::string space;
  int dim = 0;
  double hfc = 0;
  std::vector<EvalPoint> evals;  ///< ascending epochs; Table I's is the task's last epoch
  std::string video;             ///< a rollout video, relative to the report
  std::vector<HeldViewpoint> held;  ///< the viewpoint ablation, ascending hold_after_s
  std::string policy;            ///< the exported policy, relative to the repository (or the report); empty: none
  /// The exported policy's own evaluation where it is not the evaluated run
  /// (retrained without reproducing it); empty: it is the cell's run.
  std::optional<EvalPoint> policy_eval;
  std::string camera{robot::mjcf::kEgoCamera};  ///< where its images come from (a sim::view_name())
};

struct TaskResult {
  std::string task;
  int epochs = 0, demos = 0;
  std::string heatmap;           ///< relative to the report
  std::vector<CellResult> cells;
  double first_view_s = NAN;     ///< T of the viewpoint ablation: when the demonstrator's camera first rests
};

struct StudyReport {
  std::string title;
  std::string status;            ///< empty when finished, else what is still to run
  std::string setup;             ///< one paragraph: observation mode, preset, sizes
  std::vector<TaskResult> tasks;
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

/// \brief Spearman's rank correlation (ties get their mean rank); NaN when
/// either side is constant or there are fewer than 3 pairs.
double spearman(const std::vector<double>& a, const std::vector<double>& b);

/// \brief Table I as aligned plain text (for the terminal).
std::string table_one_text(const StudyReport& report);

/// \brief The best cell of a task at its last epoch: the highest success,
/// ties to the shorter mean duration; null while none has reached it.
const CellResult* best_cell(const TaskResult& task);

/// \brief Writes REPORT.md, summary.json and success_<task>.png into dir
/// (replacing them). summary.json: {"config", "cells": [{"task", "space",
/// "obs", "epochs", "episodes", "success_rate", "success_ci95",
/// "success_rate_within_paper_limit", "duration_mean_steps",
/// "viewpoint_ablation": [{"hold_after_s", "success_rate"}], "policy",
/// "policy_evaluation": null or {"episodes", "success_rate", "success_ci95"}}]},
/// one per cell that reached its last epoch.
std::filesystem::path write_report(const std::filesystem::path& dir, const StudyReport& report);

}  // namespace lookat::analysis
