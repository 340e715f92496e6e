// The study's last stage of each task: export its best cell as an
// inference-only policy, and where that cell's checkpoints are gone (a clone
// of a study), train it again and check that the retrain is the same run.
#include "study/run_outputs.h"
#include "study/runner.h"

namespace lookat::study {
namespace fs = std::filesystem;

// The best cell of a finished task, exported for evaluation without its run
// (lookat eval policies/<task>_<space>).
void StudyRunner::export_best(const analysis::TaskResult& t) {
  const std::string stage = t.task + " export";
  const analysis::CellResult* best = analysis::best_cell(t);
  if (!best || !best->test) return;
  const int epoch = best->test->epoch;  // its chosen checkpoint
  const auto stage_lock = lock_stage("export_" + t.task);
  {
    const std::lock_guard guard(export_mutex_);
    if (!exported_.insert(t.task).second) return;  // by a worker before
  }
  const Cell cell{t.task, best->space, best->camera, 0, best->rotation_frame};
  const fs::path dir = layout_.policy_dir(cell);
  if (fs::exists(dir / "policy.json")) return progress_.finished(stage, 0, true, 0);
  fs::path run = layout_.run_dir(cell);
  if (!fs::exists(policy::epoch_checkpoint(run, epoch))) {
    run = retrain(cell, epoch);
    if (run.empty()) return progress_.finished(stage, 0, false, 0);
  }
  for (const Cell& other : layout_.cells_of(t.task)) fs::remove_all(layout_.policy_dir(other));  // another best before
  const std::vector<std::string> args{"export", run.string(), "--checkpoint", std::to_string(epoch),
                                      "--out", dir.string(), "--force"};
  child(stage, 0, args, layout_.log(t.task + "_export"), [] { return std::pair{std::string(), 0.0}; });
}

// Where the best cell's checkpoints are gone (a clone of a study), its policy
// is trained again beside the study, in retrain/. The same seed and settings
// give the same run, so where the retraining reproduces the losses the study
// recorded, its policy is the one the report evaluated. Where it does not
// (another binary or CPU), the policy is another run: its chosen checkpoint
// is evaluated on its own, on the study's test seeds, and ships with those
// numbers (the report and summary.json give them beside the cell's). Returns
// the run to export.
fs::path StudyRunner::retrain(const Cell& cell, int epoch) {
  const std::string stage = StudyLayout::cell_stage(cell) + " retrain";
  const fs::path out = layout_.retrain_dir(cell);
  if (!fs::exists(final_checkpoint(out, cell.task))) {
    // A clone holds no datasets, and --report collects none of its own accord.
    for (const DatasetRef& d : layout_.datasets_of(cell)) collect(d);
    progress_.add_planned_work(train_cost(cell.task));
    train_into(cell, out, stage, cell_threads());  // as many threads as the cell had: the same arithmetic
  }
  const std::string difference =
      loss_difference(per_epoch(layout_.run_dir(cell) / "metrics.jsonl", "loss"), per_epoch(out / "metrics.jsonl", "loss"));
  if (difference.empty()) return out;
  const std::string warning = stage + " does not reproduce the study's run (" + difference +
                              "); its policy is evaluated on its own and ships with those numbers";
  {
    const std::lock_guard lock(export_mutex_);
    warnings_.push_back(warning);
  }
  progress_.event("warning: " + warning);
  if (!fs::exists(StudyLayout::summary_in(out, epoch))) progress_.add_planned_work(cost_.eval(c_.rollouts));
  evaluate_run(cell, out, stage + " eval epoch " + std::to_string(epoch), {epoch, EvalSeeds::test, {}, 0, false}, cell_threads());
  return out;
}

}  // namespace lookat::study
