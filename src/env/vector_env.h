// Several environments of one task stepped together, each on its own World
// and IK solver, in parallel threads: what a learner's batched rollouts and
// evaluations want. Episodes restart by themselves, Gymnasium's way: the step
// after an environment's episode ends resets it (its action is ignored) with
// its next seed, seed + num_envs.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "env/env.h"

namespace lookat::env {

class VectorEnv {
 public:
  /// \brief num_envs environments of `options`, stepped on `threads` threads
  /// (0: one per core, at most one per environment).
  VectorEnv(const EnvOptions& options, int num_envs, int threads = 0);
  ~VectorEnv();

  /// \brief Resets environment i to seeds[i] (one seed per environment).
  std::vector<EnvStep> reset(const std::vector<std::uint64_t>& seeds);
  /// \brief One action per environment (each of the space's dim numbers). An
  /// environment whose episode ended at the previous step is reset instead:
  /// its answer is the new episode's first observation, reward 0. The
  /// answers do not depend on the number of threads.
  std::vector<EnvStep> step(const std::vector<Eigen::VectorXd>& actions);

  int num_envs() const;
  /// \brief The seed of each environment's current episode.
  const std::vector<std::uint64_t>& seeds() const;
  const Env& env(int i) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lookat::env
