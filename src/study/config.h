// The settings of a comparative study (configs/study/*.yaml, embedded in the
// binary): which tasks and spaces, how many demonstrations, how the policies
// are trained and how often and how long they are evaluated.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "eval/ablation.h"
#include "policy/config.h"
#include "robot/mjcf.h"
#include "spaces/spaces.h"

namespace lookat::study {

/// One policy of a study: a task, a space and the camera its images come from
/// (a sim::view_name(); "ego" rides on the viewpoint arm).
struct Cell {
  std::string task, space, camera{robot::mjcf::kEgoCamera};
  /// Which training run of the cell: 0 for the first; k trains with the
  /// policy's seed + k (StudyConfig::training_seeds).
  int training_seed = 0;
  /// The frame of the space's rotations (spaces::rotation_frame_name):
  /// arm_mount, the default, or world (the first cpu study's).
  std::string rotation_frame{spaces::kDefaultRotationFrameName};
  bool operator==(const Cell&) const = default;
};

/// In seeded_spaces: the task's best space on the validation seeds, known once
/// its first training runs are evaluated.
inline constexpr const char* kBestSpace = "best";

/// The ablations a study may run on each cell's chosen checkpoint besides the
/// held viewpoint (`ablations:`), by their config names: what the policy is
/// shown (image observations only), and who moves its camera (spaces with a
/// viewpoint arm, ego camera).
inline constexpr std::pair<const char*, eval::Ablation> kStudyAblations[] = {
    {"black_image", {{}, eval::ImageContent::black}},
    {"other_image", {{}, eval::ImageContent::other_rollout}},
    {"expert_viewpoint", {{eval::ViewpointMode::expert, 0}, eval::ImageContent::seen}},
};

/// \brief The ablation of a name of kStudyAblations; std::invalid_argument naming them otherwise.
eval::Ablation study_ablation(const std::string& name);
/// \brief The name of a study's ablation: its kStudyAblations name, else its
/// folder suffix ("hold-after-2s").
std::string study_ablation_name(const eval::Ablation& ablation);

inline constexpr const char* kFirstRunsOrder = "first_runs";
inline constexpr const char* kCellByCellOrder = "cell_by_cell";

struct StudyConfig {
  std::vector<std::string> tasks{"pick_place", "microwave"};
  std::vector<std::string> spaces{"C", "E_E", "E_Q", "E_AA", "L_E", "L_Q", "L_AA"};
  /// Explicit cells, e.g. fixed-camera baselines beside active ones; empty:
  /// every task with every space, through the ego camera. Their tasks must be
  /// listed in `tasks` (which decide demos and epochs).
  std::vector<Cell> cells;
  std::map<std::string, int> demos{{"pick_place", 100}, {"microwave", 100}};  ///< demonstrations per task
  /// Tasks whose demonstrations are a dataset of one's own (teleoperated,
  /// converted) instead of the expert's: task -> file, used as it is (all its
  /// demonstrations; `demos` does not apply). A relative path is from the
  /// directory the study runs in.
  std::map<std::string, std::string> datasets;
  std::int64_t collect_seed = 0;
  int image_size = 96;                       ///< ego image width and height
  std::string preset = "cpu";                ///< policy preset (configs/policy)
  std::vector<std::string> overrides;        ///< policy settings as key=value, e.g. obs=state
  std::map<std::string, int> epochs{{"pick_place", 20}, {"microwave", 20}};  ///< training epochs per task
  int eval_every = 10;                       ///< evaluate every this many epochs (and the last)
  int rollouts = 50;                         ///< test rollouts: each cell's chosen checkpoint, once
  std::int64_t eval_seed = 1000000;          ///< first test seed
  /// Rollouts per checkpoint on the validation seeds, which choose each cell's
  /// checkpoint and each task's exported policy; 0: no validation, the last
  /// checkpoint is reported and the best space chosen on the test seeds (as
  /// studies before these keys did).
  int validation_rollouts = 0;
  std::int64_t validation_seed = 2000000;    ///< first validation seed
  int videos = 1;                            ///< MP4s of the final evaluation of each cell
  int workers = 1;                           ///< cells trained and evaluated at once
  /// Training runs of each cell whose space is in seeded_spaces (and of the
  /// task's best cell, where they list "best"): its first run and
  /// training_seeds - 1 more, each with the next policy seed; the other cells
  /// are trained once. Table I gives the mean and range over the runs.
  int training_seeds = 1;
  std::vector<std::string> seeded_spaces;
  /// With an observation through the camera: each cell's last checkpoint is
  /// also evaluated with the viewpoint held from the start and after the
  /// demonstrator's camera has reached its first view.
  bool viewpoint_ablation = true;
  /// Names of kStudyAblations, each run on each cell's chosen checkpoint on
  /// the test seeds (its first training run); other_image shows the cell's own
  /// test rollouts of the next seed, which the test evaluation then saves.
  std::vector<std::string> ablations;
  /// The order the cells run in: first_runs (every cell's first training
  /// run, then the further runs) or cell_by_cell (each cell's runs together,
  /// in the listed order, so that a study stopped early has whole cells).
  std::string run_order{kFirstRunsOrder};

  /// \brief The cells the study runs: `cells`, or tasks x spaces (ego camera),
  /// in order, each with its first training run; then the further runs of the
  /// seeded spaces named (not "best", which is known only later).
  std::vector<Cell> cell_list() const;
  /// \brief The further training runs (1 .. training_seeds - 1) of a cell.
  std::vector<Cell> further_runs(const Cell& first) const;
  /// \brief Whether seeded_spaces names the task's best space.
  bool seeds_best() const;
  int epochs_for(const std::string& task) const { return epochs.at(task); }
  int demos_for(const std::string& task) const { return demos.at(task); }
  /// The cells' policy settings: the preset with the overrides.
  policy::PolicyConfig policy_config() const;
  /// The epochs at which each cell is evaluated: every eval_every and the last.
  std::vector<int> eval_epochs(const std::string& task) const;
  /// Whether checkpoints are chosen on validation seeds (validation_rollouts > 0).
  bool validated() const { return validation_rollouts > 0; }
};

/// Names of the embedded study configs.
std::vector<std::string> study_config_names();
/// \brief An embedded config by name (cpu, paper, smoke, demo) or a .yaml file.
StudyConfig load_study_config(const std::string& name_or_path);
/// \brief Parses YAML text (`where` names it in errors); checks every value.
StudyConfig parse_study_config(const std::string& yaml, const std::string& where);
/// \brief Applies "key=value" (the value in YAML syntax), e.g. rollouts=20.
void apply_study_override(StudyConfig& config, const std::string& assignment);
/// The resolved configuration as YAML.
std::string to_yaml(const StudyConfig& config);
/// The same as a JSON object (text), for summary.json.
std::string to_json(const StudyConfig& config);

}  // namespace lookat::study
