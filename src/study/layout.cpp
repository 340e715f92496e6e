// Where a study's files lie and what its cells and stages are called (layout.h).
#include "study/layout.h"

#include <algorithm>

#include "data/dataset.h"
#include "robot/mjcf.h"

namespace lookat::study {
namespace fs = std::filesystem;

StudyLayout::StudyLayout(fs::path out, const StudyConfig& config)
    : out_(std::move(out)), config_(config), cells_(config.cell_list()) {}

std::vector<Cell> StudyLayout::cells_of(const std::string& task) const {
  std::vector<Cell> out;
  for (const Cell& c : cells_) {
    if (c.task == task && c.training_seed == 0) out.push_back(c);
  }
  return out;
}

std::vector<Cell> StudyLayout::runs_of(const Cell& first) const {
  std::vector<Cell> out;
  for (const Cell& c : cells_) {
    if (c.task == first.task && c.space == first.space && c.camera == first.camera) out.push_back(c);
  }
  return out;
}

bool StudyLayout::given_dataset(const std::string& task) const { return config_.datasets.count(task) > 0; }

fs::path StudyLayout::dataset(const std::string& task, const std::string& camera) const {
  if (given_dataset(task)) return config_.datasets.at(task);
  return out_ / "data" / (task + camera_suffix(camera) + ".h5");
}

std::vector<DatasetRef> StudyLayout::datasets() const {
  std::vector<DatasetRef> out;
  for (const Cell& c : cells_) {
    const DatasetRef d{c.task, c.camera};
    if (std::find(out.begin(), out.end(), d) == out.end()) out.push_back(d);
  }
  return out;
}

std::vector<DatasetRef> StudyLayout::datasets_of(const Cell& c) const {
  std::vector<DatasetRef> out{{c.task, c.camera}};
  const std::string spectra = spectra_camera(c.task);
  if (spectra != c.camera) out.push_back({c.task, spectra});
  return out;
}

std::string StudyLayout::spectra_camera(const std::string& task) const { return cells_of(task).front().camera; }

fs::path StudyLayout::freq_dir(const std::string& task, const std::string& rotation_frame) const {
  return out_ / "freq" / (task + frame_suffix(rotation_frame));
}

std::vector<std::string> StudyLayout::frames_of(const std::string& task) const {
  std::vector<std::string> frames;
  for (const Cell& c : cells_of(task)) {
    if (std::find(frames.begin(), frames.end(), c.rotation_frame) == frames.end()) frames.push_back(c.rotation_frame);
  }
  std::stable_partition(frames.begin(), frames.end(), [](const std::string& f) { return f == spaces::kDefaultRotationFrameName; });
  return frames;
}
fs::path StudyLayout::run_dir(const Cell& c) const { return out_ / "runs" / cell_name(c); }
fs::path StudyLayout::retrain_dir(const Cell& c) const { return out_ / "retrain" / cell_name(c); }
fs::path StudyLayout::policy_dir(const Cell& c) const { return out_ / "policies" / cell_name(c); }
fs::path StudyLayout::log(const std::string& name) const { return out_ / "logs" / (name + ".log"); }
fs::path StudyLayout::lock(const std::string& name) const { return out_ / "locks" / (name + ".lock"); }

fs::path StudyLayout::summary_in(const fs::path& run, int epoch, const eval::Ablation& ablation, EvalSeeds seeds) {
  const std::string checkpoint = (seeds == EvalSeeds::validation ? "validation_epoch_" : "epoch_") + std::to_string(epoch);
  return run / "eval" / eval::eval_folder_name(checkpoint, ablation) / "summary.json";
}

fs::path StudyLayout::summary(const Cell& c, int epoch, const eval::Ablation& ablation, EvalSeeds seeds) const {
  return summary_in(run_dir(c), epoch, ablation, seeds);
}

std::string StudyLayout::cell_name(const Cell& c) {
  return c.task + "_" + c.space + camera_suffix(c.camera) + frame_suffix(c.rotation_frame) +
         (c.training_seed ? "_seed" + std::to_string(c.training_seed) : "");
}
std::string StudyLayout::cell_stage(const Cell& c) {
  return c.task + " " + c.space + camera_stage(c.camera) + frame_stage(c.rotation_frame) +
         (c.training_seed ? " seed " + std::to_string(c.training_seed) : "");
}
std::string StudyLayout::frame_suffix(const std::string& rotation_frame) {
  return rotation_frame == spaces::kDefaultRotationFrameName ? "" : "_" + rotation_frame;
}
std::string StudyLayout::frame_stage(const std::string& rotation_frame) {
  return rotation_frame == spaces::kDefaultRotationFrameName ? "" : " (" + rotation_frame + " frame)";
}
std::string StudyLayout::dataset_name(const DatasetRef& d) { return d.task + camera_suffix(d.camera); }

std::string StudyLayout::camera_suffix(const std::string& camera) {
  if (camera == robot::mjcf::kEgoCamera) return "";
  return "_" + data::camera_file_name(camera);
}

std::string StudyLayout::camera_stage(const std::string& camera) {
  return camera == robot::mjcf::kEgoCamera ? "" : " @" + camera;
}

std::string shown_path(const fs::path& path, const fs::path& study) {
  const fs::path absolute = fs::weakly_canonical(path);
  for (fs::path dir = absolute.parent_path(); dir != dir.root_path(); dir = dir.parent_path()) {
    if (fs::exists(dir / ".git")) return fs::relative(absolute, dir).string();
  }
  return fs::relative(absolute, fs::weakly_canonical(study)).string();
}

}  // namespace lookat::study
