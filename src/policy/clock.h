// The policy's clock: when the policy observes, which recorded frames a
// training window holds, which recorded command stands for each action, how
// a live history is padded, and which actions of a predicted chunk are
// executed. Training (batches.cpp) and evaluation (eval/evaluate.cpp,
// Policy::act) take their time alignment from here alone. No libtorch.
#pragma once

#include <algorithm>
#include <deque>
#include <vector>

#include "policy/config.h"

namespace lookat::policy {

class PolicyClock {
 public:
  explicit PolicyClock(const PolicyConfig& config)
      : n_obs_(config.n_obs_steps),
        horizon_(config.horizon),
        n_action_(config.n_action_steps),
        stride_(config.frame_stride) {}

  /// Control steps per policy step (PolicyConfig::frame_stride).
  int stride() const { return stride_; }
  int n_obs() const { return n_obs_; }
  /// \brief Whether control step t of an episode is a policy frame: the policy
  /// observes there, and an action of its chunk begins there.
  bool is_policy_frame(long t) const { return t % stride_ == 0; }
  /// \brief Control steps from a window's start to its k-th policy step.
  long offset(int k) const { return static_cast<long>(k) * stride_; }
  /// \brief Control steps from policy frame k to the recorded command that its
  /// action stands for. A recorded command is reached one control step later,
  /// and a policy action at the end of its stride, so action k is the command
  /// recorded stride - 1 steps after frame k: the one that brings the robot to
  /// frame k + 1 (frame k's own command would lag the demonstration by
  /// stride - 1 steps at every action).
  long action_delay() const { return stride_ - 1; }
  /// \brief The first and last window start (control steps from an episode's
  /// first frame) of an episode of `length` steps: from n_obs - 1 policy steps
  /// before it, so that the first observations are padded, to the last start
  /// whose executed actions still begin inside it.
  long first_window_start() const { return -offset(n_obs_ - 1); }
  long last_window_start(long length) const {
    return std::max(first_window_start(), length - 1 - offset(horizon_ - n_action_));
  }
  /// \brief The recorded frame shown at control step t of an episode of
  /// `length` steps: before the episode its first frame, after it its last.
  static long padded(long t, long length) { return std::clamp(t, 0L, length - 1); }
  /// \brief Index in a predicted chunk of the first executed action: the one
  /// at the latest observation's frame; n_action_steps follow from there.
  int first_executed_action() const { return n_obs_ - 1; }
  int executed_actions() const { return n_action_; }

 private:
  int n_obs_, horizon_, n_action_, stride_;
};

/// The last n_obs observations of a live episode, oldest first, one each
/// policy frame; its first observation stands in for the frames before the
/// episode, as PolicyClock::padded does in training.
template <typename Observation>
class ObservationHistory {
 public:
  explicit ObservationHistory(const PolicyClock& clock) : n_(clock.n_obs()) {}
  void push(Observation observation) {
    if (frames_.empty()) frames_.assign(static_cast<size_t>(n_ - 1), observation);
    frames_.push_back(std::move(observation));
    while (static_cast<int>(frames_.size()) > n_) frames_.pop_front();
  }
  std::vector<Observation> frames() const { return {frames_.begin(), frames_.end()}; }

 private:
  int n_;
  std::deque<Observation> frames_;
};

}  // namespace lookat::policy
