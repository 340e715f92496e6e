// Inside the sim module only: a World's MuJoCo model and data, for the viewer
// (sim/viewer.h), which draws the same scene in a window; and the renderer's
// view culling, for the test that it changes no pixel.
#pragma once

#include <mujoco/mujoco.h>

#include "sim/world.h"

namespace lookat::sim {

struct WorldInternals {
  static const mjModel* model(const World& world);
  static mjData* data(World& world);
  static int camera_id(const World& world, View view);  ///< MuJoCo's id of a view's camera
  static void set_view_culling(World& world, bool on);  ///< on by default
  static int geoms_culled_last_frame(World& world);
};

}  // namespace lookat::sim
