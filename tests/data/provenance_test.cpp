// The robot's fingerprint changes with every number of the model.
#include "data/provenance.h"

#include <gtest/gtest.h>

#include <array>


namespace lookat::data {
namespace {

TEST(Provenance, TheRobotsHashChangesWithTheModel) {
  const robot::RobotModel& standard = robot::default_model();
  const std::string h = robot_model_hash(standard);
  EXPECT_EQ(h.size(), 16u);
  robot::RobotModel copy = standard;
  EXPECT_EQ(robot_model_hash(copy), h);
  const std::array<void (*)(robot::RobotModel&), 5> edits = {
      [](robot::RobotModel& m) { m.p_flange_cam.x() += 0.01; },
      [](robot::RobotModel& m) { m.dh[2].d += 1e-6; },
      [](robot::RobotModel& m) { m.upper[3] -= 0.1; },
      [](robot::RobotModel& m) { m.camera_fovy_deg = 60.0; },
      [](robot::RobotModel& m) { m.mounts[1].yaw += 0.01; },
  };
  for (size_t i = 0; i < edits.size(); ++i) {
    robot::RobotModel edited = standard;
    edits[i](edited);
    EXPECT_NE(robot_model_hash(edited), h) << "edit " << i;
  }
}

}  // namespace
}  // namespace lookat::data
