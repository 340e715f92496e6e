// Where a study's files lie: its datasets, spectra, runs, evaluations,
// retrains, exported policies and logs, and the names its cells and stages
// go by. One place, so that the runner, the report and the tests agree.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "eval/ablation.h"
#include "study/config.h"

namespace lookat::study {

/// Which seeds an evaluation runs on: the validation seeds, which choose a
/// cell's checkpoint, or the test seeds, which report it.
enum class EvalSeeds { test, validation };

/// A task's demonstrations with one camera's images.
struct DatasetRef {
  std::string task, camera;
  bool operator==(const DatasetRef&) const = default;
};

class StudyLayout {
 public:
  /// The layout of the study in `out` with this configuration (kept by reference).
  StudyLayout(std::filesystem::path out, const StudyConfig& config);

  const std::filesystem::path& out() const { return out_; }
  /// Every training run the study schedules from the start: each cell's first,
  /// then the further runs of its seeded spaces (StudyConfig::cell_list).
  const std::vector<Cell>& cells() const { return cells_; }
  /// \brief The cells of one task (their first runs), in the config's order.
  std::vector<Cell> cells_of(const std::string& task) const;
  /// \brief The scheduled runs of a cell, its first one included, by training seed.
  std::vector<Cell> runs_of(const Cell& first) const;

  /// \brief Whether the config names a dataset of one's own for the task.
  bool given_dataset(const std::string& task) const;
  /// \brief The task's demonstrations through a camera: the given dataset, or data/<task>[_<camera>].h5.
  std::filesystem::path dataset(const std::string& task, const std::string& camera) const;
  std::filesystem::path dataset(const DatasetRef& d) const { return dataset(d.task, d.camera); }
  /// \brief The datasets the cells need, each once, in the cells' order.
  std::vector<DatasetRef> datasets() const;
  /// \brief The datasets one cell needs: its own, and the one of its task's spectra.
  std::vector<DatasetRef> datasets_of(const Cell& cell) const;
  /// \brief The camera whose dataset the task's spectra are taken from: its first cell's.
  std::string spectra_camera(const std::string& task) const;

  /// \brief freq/<task> (the default rotation frame), freq/<task>_world.
  std::filesystem::path freq_dir(const std::string& task,
                                 const std::string& rotation_frame = std::string(spaces::kDefaultRotationFrameName)) const;
  /// \brief The rotation frames of the task's cells, the default first where a cell has it.
  std::vector<std::string> frames_of(const std::string& task) const;
  std::filesystem::path run_dir(const Cell& cell) const;
  std::filesystem::path retrain_dir(const Cell& cell) const;
  std::filesystem::path policy_dir(const Cell& cell) const;
  std::filesystem::path log(const std::string& name) const;
  std::filesystem::path lock(const std::string& name) const;
  /// \brief The summary.json of a run's evaluation at an epoch (with an
  /// ablation): eval/epoch_<n>[-hold-after-Ts|-black-image|...]/ on the test
  /// seeds, eval/validation_epoch_<n>/ on the validation seeds.
  static std::filesystem::path summary_in(const std::filesystem::path& run, int epoch,
                                          const eval::Ablation& ablation = {}, EvalSeeds seeds = EvalSeeds::test);
  std::filesystem::path summary(const Cell& cell, int epoch, const eval::Ablation& ablation = {},
                                EvalSeeds seeds = EvalSeeds::test) const;

  /// \brief "pick_place_L_E", "occluded_pick_M_E_overview", "pick_place_E_E_world_seed1":
  /// folder and file names.
  static std::string cell_name(const Cell& cell);
  /// \brief "pick_place L_E", "occluded_pick M_E @static:overview": what progress shows.
  static std::string cell_stage(const Cell& cell);
  static std::string dataset_name(const DatasetRef& d);
  /// \brief "" for the ego camera (so that studies without explicit cells keep
  /// their names), else "_overview", "_top", "_wrist".
  static std::string camera_suffix(const std::string& camera);
  /// \brief "" for the ego camera, else " @<camera>".
  static std::string camera_stage(const std::string& camera);
  /// \brief "" for the default rotation frame, else "_world".
  static std::string frame_suffix(const std::string& rotation_frame);
  /// \brief "" for the default rotation frame, else " (world frame)".
  static std::string frame_stage(const std::string& rotation_frame);

 private:
  std::filesystem::path out_;
  const StudyConfig& config_;
  std::vector<Cell> cells_;
};

/// \brief A path as a report shows it: from the repository's root when it
/// lies in a git work tree (results/cpu/policies/...), else from `study`.
std::string shown_path(const std::filesystem::path& path, const std::filesystem::path& study);

}  // namespace lookat::study
