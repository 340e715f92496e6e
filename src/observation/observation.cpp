#include "observation/observation.h"

#include <stdexcept>

namespace lookat::observation {

bool uses_image(policy::ObsMode mode) { return mode == policy::ObsMode::image; }
bool uses_visible(policy::ObsMode mode) { return mode == policy::ObsMode::visible; }

Eigen::VectorXd state_vector(policy::ObsMode mode, const spaces::Space& space, const robot::RobotModel& model,
                             const Frame& frame) {
  const Eigen::VectorXd robot_state = spaces::encode(space, model, frame.qpos);
  std::span<const double> extra;
  if (mode == policy::ObsMode::privileged) extra = frame.object;
  if (uses_visible(mode)) {
    if (frame.visible.empty()) throw std::invalid_argument("a visible observation needs the visible keypoints");
    extra = frame.visible;
  }
  Eigen::VectorXd full(robot_state.size() + static_cast<long>(extra.size()));
  full << robot_state, Eigen::Map<const Eigen::VectorXd>(extra.data(), static_cast<long>(extra.size()));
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
