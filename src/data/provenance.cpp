#include "data/provenance.h"

#include <stdexcept>

#include "base/fnv1a.h"
#include "lookat_commit.h"  // generated at every build: LOOKAT_COMMIT

namespace lookat::data {

std::string lookat_commit() { return LOOKAT_COMMIT; }

std::string robot_model_hash(const robot::RobotModel& model) {
  base::Fnv1a hash;
  const auto numbers = [&hash](const double* first, long count) {
    hash.mix_values(std::span<const double>(first, static_cast<size_t>(count)));
  };
  for (const robot::DhRow& row : model.dh) {
    for (double v : {row.a, row.d, row.alpha}) numbers(&v, 1);
  }
  for (const robot::ArmMount& mount : model.mounts) {
    numbers(mount.p_world_base0.data(), 3);
    numbers(&mount.yaw, 1);
  }
  for (const robot::Config* c : {&model.lower, &model.upper, &model.home}) numbers(c->data(), c->size());
  numbers(model.p_flange_tcp.data(), 3);
  numbers(model.R_flange_tcp.data(), 9);
  numbers(model.p_flange_cam.data(), 3);
  numbers(model.R_cam_view.data(), 9);
  numbers(&model.camera_fovy_deg, 1);
  numbers(&model.gripper_max_width, 1);
  return hash.text();
}

void require_same_robot(const std::string& recorded, const robot::RobotModel& model, const std::string& what,
                        const std::string& remedy) {
  if (recorded.empty()) return;
  const std::string ours = robot_model_hash(model);
  if (recorded != ours) {
    throw std::invalid_argument(what + " another robot (robot_model_hash " + recorded + ", this robot's is " + ours +
                                "); " + remedy);
  }
}

}  // namespace lookat::data
