// A trained policy as an actor of the rollout loop (eval/rollouts.h): the
// one part of eval that links libtorch, in a target of its own
// (lookat_eval_policy), so that the loop with any other actor does not.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "eval/rollouts.h"
#include "policy/policy.h"

namespace lookat::eval {

/// \brief A trained policy (named `name` in messages) as an actor for these
/// seeds, one libtorch thread per worker; it keeps a reference to `net`.
/// Throws std::invalid_argument when the policy was trained for another robot
/// or a seed is one of its training demonstrations'.
Actor actor_of(policy::Policy& net, const robot::RobotModel& model, const std::vector<std::uint64_t>& seeds,
               const std::string& name);

}  // namespace lookat::eval
