// The observation contract: one piece of code turns what a control step offers
// (the measured configuration, the task's object state, the ego image) into
// what the policy sees in its mode, for a dataset frame in training and for a
// live world in evaluation alike. No libtorch, no MuJoCo.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "observation/mode.h"
#include "robot/robot_model.h"
#include "spaces/spaces.h"

namespace lookat::observation {

/// One environment's observation at one step, in a run's space and mode.
struct Observation {
  Eigen::VectorXd state;              ///< robot state in the space (+ object state when privileged)
  std::vector<std::uint8_t> rgb;  ///< H x W x 3 in image mode (the policy's camera), else empty
};

/// What one control step offers, wherever it comes from.
struct Frame {
  const robot::Config& qpos;             ///< measured configuration c
  std::span<const double> object;        ///< the task's object state (sim::World::object_state's layout)
  std::span<const std::uint8_t> rgb;  ///< H x W x 3 from the policy's camera, or empty when the mode needs none
  std::span<const double> visible = {};  ///< sim::World::visible_state's layout, or empty when the mode needs none
};

/// \brief Whether a space suits the camera a mode sees through (a
/// sim::view_name(): "ego" rides on the viewpoint arm, the others do not);
/// throws std::invalid_argument saying what to use instead. A mode that sees
/// no camera (privileged) suits every pair.
void check_camera(ObsMode mode, const spaces::Space& space, const std::string& camera);

/// \brief The low-dimensional part: the robot state in the space, followed by
/// the object state in privileged mode, the visible keypoints in visible mode;
/// throws when visible mode gets none.
Eigen::VectorXd state_vector(ObsMode mode, const spaces::Space& space, const robot::RobotModel& model,
                             const Frame& frame, spaces::RotationFrame rotation_frame = spaces::kDefaultRotationFrame);

/// \brief The whole observation; throws when image mode gets no image.
Observation observe(ObsMode mode, const spaces::Space& space, const robot::RobotModel& model,
                    const Frame& frame, spaces::RotationFrame rotation_frame = spaces::kDefaultRotationFrame);

}  // namespace lookat::observation
