// Inside the sim module only: a World's MuJoCo model and data, for the viewer
// (sim/viewer.h), which draws the same scene in a window.
#pragma once

#include <mujoco/mujoco.h>

#include "sim/world.h"

namespace lookat::sim {

struct WorldInternals {
  static const mjModel* model(const World& world);
  static mjData* data(World& world);
  static int camera_id(const World& world, View view);  ///< MuJoCo's id of a view's camera
};

}  // namespace lookat::sim
