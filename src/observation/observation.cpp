#include "observation/observation.h"

#include <stdexcept>

namespace lookat::observation {

bool uses_image(policy::ObsMode mode) { return mode == policy::ObsMode::image; }

Eigen::VectorXd state_vector(policy::ObsMode mode, const spaces::Space& space, const robot::RobotModel& model,
                             const Frame& frame) {
  const Eigen::VectorXd robot_state = spaces::encode(space, model, frame.qpos);
  if (mode != policy::ObsMode::privileged) return robot_state;
  Eigen::VectorXd full(robot_state.size() + static_cast<long>(frame.object.size()));
  full << robot_state, Eigen::Map<const Eigen::VectorXd>(frame.object.data(), static_cast<long>(frame.object.size()));
  return full;
}

Observation observe(policy::ObsMode mode, const spaces::Space& space, const robot::RobotModel& model,
                    const Frame& frame) {
  Observation o;
  o.state = state_vector(mode, space, model, frame);
  if (uses_image(mode)) {
    if (frame.ego_rgb.empty()) throw std::invalid_argument("an image observation needs the ego image");
    o.ego_rgb.assign(frame.ego_rgb.begin(), frame.ego_rgb.end());
  }
  return o;
}

}  // namespace lookat::observation
