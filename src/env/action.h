// How one action of a state-action space is carried out on the robot: its
// configuration (decoded through the space's IK, warm-started from the
// current command) reached over `stride` control steps by linear
// interpolation, as the demonstrations move between the policy's frames.
// Evaluation and the environment share it.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "ik/ik_solver.h"
#include "sim/world.h"
#include "spaces/spaces.h"

namespace lookat::env {

/// The joint commands that carry out one action.
struct Move {
  std::vector<robot::Config> commands;  ///< one per control step; the last is the decoded action
  bool converged = true;                ///< whether the decode converged
};

/// \brief The move of `action` from c_now over `stride` control steps (at
/// least 1). With hold_viewpoint, the viewpoint arm keeps c_now's joints and
/// the action's camera part is ignored (spaces::decode_gripper_arm). The
/// action's rotations are in `frame`.
Move plan_move(const spaces::Space& space, ik::Solver& solver, const Eigen::VectorXd& action,
               const robot::Config& c_now, int stride, bool hold_viewpoint = false,
               spaces::RotationFrame frame = spaces::kDefaultRotationFrame);

/// \brief Plans the move from the world's command and steps the world through
/// it. Returns whether the decode converged.
bool execute(const spaces::Space& space, ik::Solver& solver, const Eigen::VectorXd& action, sim::World& world,
             int stride = 1);

}  // namespace lookat::env
