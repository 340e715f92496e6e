#include "analysis/viewpoint.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "data/dataset.h"
#include "robot/kinematics.h"

namespace lookat::analysis {

double first_view_time_s(const std::filesystem::path& dataset, const robot::RobotModel& model) {
  const data::DatasetReader reader(dataset);
  const double dt = 1.0 / reader.info().control_hz;
  std::vector<double> times;
  for (int i = 0; i < reader.info().num_demos; ++i) {
    const data::Episode e = reader.episode(i, /*images=*/false);
    std::vector<robot::Vec3> p_world_cam;
    for (const robot::Config& q : e.qpos) p_world_cam.push_back(robot::forward_kinematics(model, q).camera.p_world);
    if (p_world_cam.size() < 3) continue;
    std::vector<double> speed(p_world_cam.size() - 1);
    for (size_t t = 0; t + 1 < p_world_cam.size(); ++t) speed[t] = (p_world_cam[t + 1] - p_world_cam[t]).norm() / dt;
    const double peak = *std::max_element(speed.begin(), speed.end());
    if (peak <= 0) continue;
    for (size_t t = 0; t < speed.size(); ++t) {
      if ((p_world_cam[t] - p_world_cam[0]).norm() > 0.05 && speed[t] < 0.1 * peak) {
        times.push_back((t + 1) * dt);
        break;
      }
    }
  }
  if (times.empty()) throw std::runtime_error(dataset.string() + ": the camera never comes to rest after moving");
  std::nth_element(times.begin(), times.begin() + times.size() / 2, times.end());
  return std::round(times[times.size() / 2] * 10.0) / 10.0;
}

}  // namespace lookat::analysis
