// The study runner's state and its stages, shared by the files that implement
// them (internal to study): runner.cpp prepares the folder and schedules the
// stages, stages.cpp runs collection, spectra, training and evaluation,
// export.cpp exports (and where needed retrains) each task's best cell,
// gather.cpp reads what is finished into the report.
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "analysis/report.h"
#include "eval/ablation.h"
#include "policy/config.h"
#include "robot/robot_model.h"
#include "study/cost_model.h"
#include "study/layout.h"
#include "study/progress.h"
#include "study/stage_lock.h"
#include "study/study.h"

namespace lookat::study {

class StudyRunner {
 public:
  StudyRunner(const StudyOptions& o, const std::function<void(const StudyEvent&)>& on_event,
              const std::function<bool()>& stop);
  StudyResult run();

 private:
  // runner.cpp
  void prepare();
  void run_all();
  /// The work of one part run: the cell of --cell with its datasets, or every
  /// cell and dataset of the study. Progress counts it and run() does it.
  struct PartWork {
    std::vector<Cell> cells;
    std::vector<DatasetRef> datasets;
    bool one_cell = false;
  };
  PartWork part_work() const;
  StudyProgress::Totals totals() const;
  /// Holds the stage's lock (study/stage_lock.h) while the returned object
  /// lives: what another runner finished meanwhile is then found on disk and
  /// reused. Each stage takes its own, first thing.
  std::unique_ptr<StageLock> lock_stage(const std::string& name);
  /// Runs `lookat args` as a child process (killable, resumable) for a stage.
  /// status: what the child has done, as text and as a fraction of the stage;
  /// earlier_s: the time an interrupted run of this stage spent before, so
  /// that its wall time counts every invocation.
  void child(const std::string& stage, double cost, const std::vector<std::string>& args,
             const std::filesystem::path& log, const std::function<std::pair<std::string, double>()>& status,
             double earlier_s = 0);

  // stages.cpp
  void collect(const DatasetRef& d);
  void frequency(const std::string& task);
  void cell(const Cell& c, int threads);
  void train(const Cell& c, int threads);
  void train_into(const Cell& c, const std::filesystem::path& run, const std::string& stage, int threads);
  /// One evaluation of a cell's checkpoint: on which seeds, with what
  /// ablation, how many videos, whether it saves its rollouts.
  struct Evaluation {
    int epoch = 0;
    EvalSeeds seeds = EvalSeeds::test;
    eval::Ablation ablation;
    int videos = 0;
    bool save_rollouts = false;
  };
  void evaluate(const Cell& c, const Evaluation& e, int threads);
  void evaluate_run(const Cell& c, const std::filesystem::path& run, const std::string& stage, const Evaluation& e,
                    int threads);

  // export.cpp
  void export_best(const analysis::TaskResult& task);
  std::filesystem::path retrain(const Cell& c, int epoch);

  // gather.cpp
  analysis::StudyReport gather() const;
  analysis::StudyReport write_report();

  /// The held viewpoint runs when the policy sees through the moving
  /// camera: held from the start, and after the demonstrator's first view (T,
  /// known once the task's data exist; 2 s stands in before). A fixed-camera
  /// cell has no viewpoint to hold.
  bool ablation() const { return c_.viewpoint_ablation && policy::through_camera(policy_.obs); }
  std::vector<double> holds(const Cell& cell) const;
  /// T of a held evaluation already in a cell's run folder (0: none), for a
  /// study's clone that has its evaluations and not its data.
  double held_on_disk(const Cell& cell) const;
  /// The evaluations of a cell's chosen checkpoint on the test seeds besides
  /// its own: the held viewpoints, then the config's ablations that apply to
  /// it (of its first training run, its camera the ego one).
  std::vector<eval::Ablation> ablations(const Cell& cell) const;
  /// Whether a cell's test evaluation saves its rollouts: another evaluation shows their images.
  bool saves_test_rollouts(const Cell& cell) const;
  /// The further training runs of each finished task's best cell where
  /// seeded_spaces names "best" and the cell's space is not seeded already.
  std::vector<Cell> best_further_runs() const;
  /// The seeds of the learning curve: the validation seeds where the study has them.
  EvalSeeds curve_seeds() const { return c_.validated() ? EvalSeeds::validation : EvalSeeds::test; }
  /// The checkpoint a cell reports: chosen on its validation curve once that
  /// is complete (0 before), or the last without validation seeds.
  int chosen_epoch(const Cell& c) const;
  /// The same, from a cell's curve already read (on curve_seeds(), in epoch order).
  int chosen_on(const std::string& task, const std::vector<analysis::EvalPoint>& curve) const;
  /// The evaluations of a cell after its curve: the chosen checkpoint on the
  /// test seeds (where the curve is not already on them), then held.
  int evaluations_after_curve(const Cell& c) const { return (c_.validated() ? 1 : 0) + static_cast<int>(ablations(c).size()); }
  /// Rollouts of an evaluation on these seeds.
  int rollouts(EvalSeeds seeds) const { return seeds == EvalSeeds::validation ? c_.validation_rollouts : c_.rollouts; }
  std::int64_t first_seed(EvalSeeds seeds) const { return seeds == EvalSeeds::validation ? c_.validation_seed : c_.eval_seed; }
  /// Whether every evaluation of a cell (its curve, its chosen checkpoint on
  /// the test seeds, each ablation) is done.
  bool evaluated(const Cell& c) const;
  /// Whether every evaluation of a task's cells is done.
  bool task_finished(const analysis::TaskResult& t) const;
  std::filesystem::path final_checkpoint(const std::filesystem::path& run, const std::string& task) const;
  /// libtorch threads of a cell when the study's workers share the machine.
  int cell_threads() const;
  /// libtorch threads of a cell run alone (--cell): --threads, else every core.
  int part_threads() const;
  /// Cells run at once: the config's workers, no more than there are cells.
  int workers() const;
  double train_cost(const std::string& task) const;
  double collect_cost(const std::string& task) const { return cost_.collect(task, layout_.given_dataset(task)); }
  bool stopping() const { return stop_(); }

  const StudyOptions& o_;
  const StudyConfig& c_;
  const robot::RobotModel& model_;
  const std::function<bool()>& stop_;
  const policy::PolicyConfig policy_;  // the preset with the overrides
  const StudyLayout layout_;
  const CostModel cost_;
  StudyProgress progress_;
  // Written while the datasets are collected or read back (data_mutex_ guards them).
  mutable std::mutex data_mutex_;
  std::map<std::string, long> dataset_steps_;   // task -> its first dataset's control steps
  std::map<std::string, double> first_view_s_;  // task -> T of the viewpoint ablation
  std::mutex report_mutex_;                     // one report writer at a time
  std::mutex export_mutex_;                     // guards exported_ and warnings_
  std::set<std::string> exported_;              // tasks whose export this run has seen to
  std::vector<std::string> warnings_;
  std::filesystem::path program_;  // the frozen copy of the binary the children run
};

}  // namespace lookat::study
