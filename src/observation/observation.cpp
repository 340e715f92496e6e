#include "observation/observation.h"
#include "robot/mjcf.h"

#include <stdexcept>

namespace lookat::observation {

void check_camera(ObsMode mode, const spaces::Space& space, const std::string& camera) {
  if (!uses_image(mode) && !uses_visible(mode)) return;
  const std::string name(space.name);
  const bool ego = camera == robot::mjcf::kEgoCamera;  // sim::view_name(sim::View::ego); observation sees no sim
  if (space.viewpoint_arm && !ego) {
    throw std::invalid_argument("space " + name + " moves the viewpoint arm, but the images come from camera " +
                                camera + ", which does not ride on it; train M_C or M_E on them, or collect "
                                "with --camera ego");
  }
  if (!space.viewpoint_arm && ego) {
    throw std::invalid_argument("space " + name + " leaves the viewpoint arm parked, so its ego camera would look "
                                "past the table; collect the data with a fixed camera (--camera static:overview, "
                                "static:top or wrist), or train a space that moves the camera");
  }
}

Eigen::VectorXd state_vector(ObsMode mode, const spaces::Space& space, const robot::RobotModel& model,
                             const Frame& frame, spaces::RotationFrame rotation_frame) {
  const Eigen::VectorXd robot_state = spaces::encode(space, model, frame.qpos, rotation_frame);
  std::span<const double> extra;
  if (mode == ObsMode::privileged) extra = frame.object;
  if (uses_visible(mode)) {
    if (frame.visible.empty()) throw std::invalid_argument("a visible observation needs the visible keypoints");
    extra = frame.visible;
  }
  Eigen::VectorXd full(robot_state.size() + static_cast<long>(extra.size()));
  full << robot_state, Eigen::Map<const Eigen::VectorXd>(extra.data(), static_cast<long>(extra.size()));
  return full;
}

Observation observe(ObsMode mode, const spaces::Space& space, const robot::RobotModel& model,
                    const Frame& frame, spaces::RotationFrame rotation_frame) {
  Observation o;
  o.state = state_vector(mode, space, model, frame, rotation_frame);
  if (uses_image(mode)) {
    if (frame.rgb.empty()) throw std::invalid_argument("an image observation needs the camera's image");
    o.rgb.assign(frame.rgb.begin(), frame.rgb.end());
  }
  return o;
}

}  // namespace lookat::observation
