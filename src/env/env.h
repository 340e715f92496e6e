// A task as an environment in the Gymnasium manner, for learners outside
// lookat (the Python module's make_env): reset with a seed, step with one
// action in a state-action space (reached through the space's IK over
// frame_stride control steps, as evaluation does), observations through the
// observation contract of training and evaluation, success and whether the
// observing camera has the task's target in view.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "observation/observation.h"
#include "robot/robot_model.h"
#include "sim/world.h"
#include "spaces/spaces.h"

namespace lookat::env {

struct EnvOptions {
  std::string task = "pick_place";
  const robot::RobotModel* model = nullptr;  ///< required: the robot
  const spaces::Space* space = nullptr;      ///< required: the actions' (and the state's) space
  /// The frame of the space's rotations (a policy's rotation_frame()).
  spaces::RotationFrame rotation_frame = spaces::kDefaultRotationFrame;
  observation::ObsMode obs = observation::ObsMode::image;
  sim::View camera = sim::View::ego;  ///< the camera the policy sees through (image and visible modes)
  int image_size = 96;                ///< square images of that camera
  int frame_stride = 1;               ///< control steps per action (kControlHz / frame_stride actions a second)
  int max_steps = 0;                  ///< control steps before truncation; 0: the task's episode limit
};

/// What reset and step return.
struct EnvStep {
  observation::Observation observation;  ///< state in the space (+ object or keypoints), image in image mode
  robot::Config qpos{};                  ///< the measured configuration c (what datasets store as obs/qpos)
  double reward = 0;                     ///< 1 at the step the task succeeds, else 0
  bool terminated = false;               ///< the task succeeded
  bool truncated = false;                ///< max_steps reached without success
  bool success = false;
  bool ik_converged = true;              ///< whether this step's action decoded within the IK's tolerances
  int steps = 0;                         ///< control steps since reset
  /// The observing camera's share of the task's target (World::target_visible_fraction)
  /// and whether it counts as in view; NaN / false in privileged mode (no camera).
  double target_visible_fraction = 0;
  bool target_in_view = false;
};

class Env {
 public:
  /// \brief Throws std::invalid_argument naming a bad task, a missing space or
  /// robot, a space that does not suit the camera, or a bad size or stride.
  explicit Env(const EnvOptions& options);
  ~Env();
  Env(Env&&) noexcept;

  /// \brief A new episode: the same seed gives the same episode.
  EnvStep reset(std::uint64_t seed);
  /// \brief One action (the space's dim numbers) over frame_stride control
  /// steps; throws std::invalid_argument for a wrong size, std::logic_error
  /// before reset or after the episode ended.
  EnvStep step(const Eigen::VectorXd& action);
  /// \brief One control step commanding the configuration as it is, as the
  /// scripted expert and teleoperation do (no IK). Unlike step() it goes on
  /// after success, as demonstrations record a short tail; throws
  /// std::logic_error before reset or once max_steps are reached.
  EnvStep step_command(const robot::Config& command);
  /// \brief A picture for a person: the overview camera, or another view.
  sim::Image render(sim::View view = sim::View::overview, int width = 0, int height = 0);

  const EnvOptions& options() const;
  int action_dim() const;
  int state_dim() const;
  int max_steps() const;
  /// \brief Bounds of the actions (spaces::bounds) and of the robot part of the state.
  spaces::Bounds action_bounds() const;
  std::vector<std::string> state_labels() const;
  const sim::World& world() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lookat::env
