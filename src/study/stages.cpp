// The study's stages of data and of each cell: collecting (or checking) a
// task's demonstrations, their spectra, and a cell's training and
// evaluations. Each finds what is finished on disk and reuses it.
#include <algorithm>
#include <chrono>
#include <thread>

#include "analysis/frequency.h"
#include "analysis/viewpoint.h"
#include "data/dataset.h"
#include "data/rollout_table.h"
#include "expert/collect.h"
#include "robot/mjcf.h"
#include "sim/world.h"
#include "spaces/spaces.h"
#include "study/run_outputs.h"
#include "study/runner.h"
#include "study/worker_pool.h"

namespace lookat::study {
namespace fs = std::filesystem;
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

void StudyRunner::collect(const DatasetRef& d) {
  const auto lock = lock_stage("collect_" + StudyLayout::dataset_name(d));
  const std::string& task = d.task;
  const std::string stage = task + StudyLayout::camera_stage(d.camera) + " collect";
  const fs::path file = layout_.dataset(d);
  const auto note_dataset_steps = [&] {
    const long steps = data::DatasetReader(file).info().total_steps;
    // T of the ablation: from the demonstrations whose camera moves.
    const bool moving = d.camera == robot::mjcf::kEgoCamera;
    const double first_view = ablation() && moving ? analysis::first_view_time_s(file, model_) : 0.0;
    const std::lock_guard guard(data_mutex_);
    dataset_steps_.emplace(task, steps);  // the first dataset's; the others' differ little
    if (moving) first_view_s_[task] = first_view;
  };
  if (layout_.given_dataset(task)) {  // one's own: checked, never collected
    if (!fs::exists(file)) {
      throw std::runtime_error("datasets: " + file.string() + " (the demonstrations of " + task +
                               ") does not exist; record it (lookat teleop, lookat collect) or fix the path");
    }
    const data::DatasetInfo info = data::DatasetReader(file).info();
    const auto refuse = [&](const std::string& what) {
      throw std::runtime_error("datasets: " + file.string() + " " + what);
    };
    if (info.task != task) refuse("holds task " + info.task + ", not " + task);
    if (info.camera != d.camera) refuse("has " + info.camera + " images, and a cell of " + task + " needs " + d.camera);
    if (policy::through_camera(policy_.obs) && (info.image_width != c_.image_size || info.image_height != c_.image_size)) {
      refuse("has " + std::to_string(info.image_width) + "x" + std::to_string(info.image_height) +
             " images, and the study's image_size is " + std::to_string(c_.image_size));
    }
    note_dataset_steps();
    return progress_.finished(stage, 0, true, 0);
  }
  if (fs::exists(file)) {
    note_dataset_steps();
    return progress_.finished(stage, 0, true, collect_cost(task));
  }
  progress_.event(stage);
  const auto t0 = std::chrono::steady_clock::now();
  expert::CollectOptions co;
  co.task = task;
  co.model = &model_;
  co.episodes = c_.demos_for(task);
  co.seed = static_cast<std::uint64_t>(c_.collect_seed);
  co.out = file;
  co.camera = sim::parse_view(d.camera);
  co.image_width = co.image_height = c_.image_size;
  co.workers = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  co.resume = fs::exists(expert::parts_folder(co.out));
  const expert::CollectResult r = expert::collect(
      co,
      [&](const expert::CollectProgress& p) {
        progress_.event(stage + " " + std::to_string(p.successes) + "/" + std::to_string(p.target) + " demos", stage,
                        collect_cost(task) * p.successes / std::max(1, p.target));
      },
      stop_);
  if (r.interrupted) throw Interrupted{};
  note_dataset_steps();
  progress_.finished(stage, seconds_since(t0), false, collect_cost(task));
}

void StudyRunner::frequency(const std::string& task) {
  const auto lock = lock_stage("freq_" + task);
  const std::string stage = task + " freq";
  const std::vector<std::string> frames = layout_.frames_of(task);
  const auto done = [&](const std::string& frame) {
    return fs::exists(analysis::frequency_files(layout_.freq_dir(task, frame)).json);
  };
  if (std::all_of(frames.begin(), frames.end(), done)) return progress_.finished(stage, 0, true, 0);
  progress_.event(stage);
  const auto t0 = std::chrono::steady_clock::now();
  // On the task's first dataset, in the spaces of its cells, in each frame its cells give rotations in.
  std::vector<std::string> task_spaces;
  for (const Cell& c : layout_.cells_of(task)) {
    if (std::find(task_spaces.begin(), task_spaces.end(), c.space) == task_spaces.end()) task_spaces.push_back(c.space);
  }
  for (const std::string& frame : frames) {
    if (done(frame)) continue;
    const analysis::FrequencyAnalysis a = analysis::analyse_dataset(
        layout_.dataset(task, layout_.spectra_camera(task)), task_spaces, model_, spaces::parse_rotation_frame(frame));
    // hfc.json is written last (after spectrum.csv): its presence marks the frame finished.
    analysis::write_frequency_outputs(a, layout_.freq_dir(task, frame), /*force=*/true);
  }
  progress_.finished(stage, seconds_since(t0), false, 0);
}

void StudyRunner::cell(const Cell& c, int threads) {
  const auto lock = lock_stage("cell_" + StudyLayout::cell_name(c));
  train(c, threads);
  // The curve; without validation seeds it is on the test seeds, and its last
  // point is the cell's test evaluation (with the videos).
  const int last = c_.epochs_for(c.task);
  const int videos = c.training_seed == 0 ? c_.videos : 0;  // of the first run
  const bool save = saves_test_rollouts(c);
  for (int epoch : c_.eval_epochs(c.task)) {
    const bool is_test = !c_.validated() && epoch == last;
    evaluate(c, {epoch, curve_seeds(), {}, is_test ? videos : 0, is_test && save}, threads);
  }
  const int chosen = chosen_epoch(c);
  if (c_.validated()) evaluate(c, {chosen, EvalSeeds::test, {}, videos, save}, threads);
  for (const eval::Ablation& a : ablations(c)) evaluate(c, {chosen, EvalSeeds::test, a, 0, false}, threads);
}

void StudyRunner::train(const Cell& cell, int threads) {
  const std::string stage = StudyLayout::cell_stage(cell) + " train";
  // A cell evaluated at every point needs no training, even where its
  // checkpoints are gone (a clone of a study holds its light outputs only).
  if (fs::exists(final_checkpoint(layout_.run_dir(cell), cell.task)) || evaluated(cell)) {
    return progress_.finished(stage, 0, true, train_cost(cell.task));
  }
  train_into(cell, layout_.run_dir(cell), stage, threads);
}

void StudyRunner::train_into(const Cell& cell, const fs::path& run, const std::string& stage, int threads) {
  const std::string& task = cell.task;
  const int epochs = c_.epochs_for(task);
  std::vector<std::string> args{"train", "--data", layout_.dataset(task, cell.camera).string(), "--space", cell.space,
                                "--preset", c_.preset, "--epochs", std::to_string(epochs), "--out", run.string()};
  double earlier_s = 0;
  if (policy::can_resume(run)) {
    args.push_back("--resume");
    earlier_s = seconds_trained(run / "metrics.jsonl");
  } else {
    // Stopped before its first epoch, or its checkpoints are gone (a clone):
    // nothing to continue, and its old metrics must not count as work done.
    fs::remove_all(run);
  }
  args.insert(args.end(), c_.overrides.begin(), c_.overrides.end());
  args.push_back("checkpoint_every=" + std::to_string(c_.eval_every));
  if (cell.rotation_frame != spaces::kDefaultRotationFrameName) {
    args.insert(args.begin() + 1, {"--rotation-frame", cell.rotation_frame});
  }
  if (cell.training_seed > 0) args.push_back("seed=" + std::to_string(policy_.seed + cell.training_seed));
  args.push_back("threads=" + std::to_string(threads));
  child(stage, train_cost(task), args, layout_.log(StudyLayout::cell_name(cell) + "_train"), [&] {
    const long done = count_lines(run / "metrics.jsonl");
    return std::pair{std::to_string(done) + "/" + std::to_string(epochs) + " epochs", double(done) / epochs};
  }, earlier_s);
}

void StudyRunner::evaluate(const Cell& cell, const Evaluation& e, int threads) {
  const std::string stage = StudyLayout::cell_stage(cell) + (e.seeds == EvalSeeds::validation ? " validate" : " eval") +
                            " epoch " + std::to_string(e.epoch) +
                            (e.ablation.none() ? "" : " " + study_ablation_name(e.ablation));
  evaluate_run(cell, layout_.run_dir(cell), stage, e, threads);
}

void StudyRunner::evaluate_run(const Cell& cell, const fs::path& run, const std::string& stage, const Evaluation& e,
                               int threads) {
  const fs::path file = StudyLayout::summary_in(run, e.epoch, e.ablation, e.seeds);
  const int n = rollouts(e.seeds);
  if (fs::exists(file)) return progress_.finished(stage, 0, true, cost_.eval(n));
  const fs::path out = file.parent_path();
  std::vector<std::string> args{"eval", run.string(), "--checkpoint", std::to_string(e.epoch),
                                "--episodes", std::to_string(n), "--seed", std::to_string(first_seed(e.seeds)),
                                "--workers", std::to_string(threads), "--video", std::to_string(e.videos),
                                "--viewpoint", eval::to_string(e.ablation.viewpoint),
                                "--image", eval::to_string(e.ablation.image), "--out", out.string()};
  if (e.ablation.image == eval::ImageContent::other_rollout) {
    // The cell's own test rollouts, each shown the next seed's.
    args.insert(args.end(), {"--donor", StudyLayout::summary_in(run, e.epoch).parent_path().string()});
  }
  if (e.save_rollouts) args.push_back("--save-rollouts");
  if (fs::exists(out / data::kRolloutTableFile)) args.push_back("--resume");
  const std::string log = std::string(run == layout_.run_dir(cell) ? "" : "retrain_") + StudyLayout::cell_name(cell) +
                          "_eval_" + out.filename().string();
  child(stage, cost_.eval(n), args, layout_.log(log), [&] {
    const long rows = std::max(0L, count_lines(out / data::kRolloutTableFile) - 1);
    return std::pair{std::to_string(rows) + "/" + std::to_string(n) + " rollouts", double(rows) / n};
  });
  write_report();  // so that a long study's results can be read as they come
}

}  // namespace lookat::study
