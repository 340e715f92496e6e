// Look-at configurations for tests (camera on the TCP, upright, within
// limits), made offline by tests/ik/make_lookat_goals.py and checked by
// forward kinematics in ik_solver_test: goals that exist whether or not the
// solver under test finds them.
#pragma once

#include <array>
#include <vector>

#include "robot/robot_model.h"

namespace lookat::testing {

inline const std::vector<robot::Config>& lookat_goals() {
  static const std::vector<robot::Config> goals = [] {
    constexpr std::array<std::array<double, robot::kConfigDim>, 48> table = {{
#include "ik/lookat_goals.inc"
    }};
    std::vector<robot::Config> out;
    for (const auto& row : table) out.push_back(Eigen::Map<const robot::Config>(row.data()));
    return out;
  }();
  return goals;
}

}  // namespace lookat::testing
