// Carrying out one action of a space over a few control steps (action.h).
#include "env/action.h"

#include <stdexcept>

namespace lookat::env {

Move plan_move(const spaces::Space& space, ik::Solver& solver, const Eigen::VectorXd& action,
               const robot::Config& c_now, int stride, bool hold_viewpoint, spaces::RotationFrame frame) {
  if (stride < 1) throw std::invalid_argument("a move needs at least one control step");
  const spaces::Decoded d = hold_viewpoint ? spaces::decode_gripper_arm(space, solver, action, c_now, frame)
                                           : spaces::decode(space, solver, action, c_now, frame);
  Move m;
  m.converged = d.ik.status == ik::Status::converged;
  for (int k = 1; k <= stride; ++k) m.commands.push_back(c_now + (static_cast<double>(k) / stride) * (d.q - c_now));
  m.commands.back() = d.q;  // exactly, without rounding
  return m;
}

bool execute(const spaces::Space& space, ik::Solver& solver, const Eigen::VectorXd& action, sim::World& world,
             int stride) {
  const Move m = plan_move(space, solver, action, world.command(), stride);
  for (const robot::Config& q : m.commands) world.step(q);
  return m.converged;
}

}  // namespace lookat::env
