// The policy's clock, once for training and evaluation: a training window
// holds exactly the frames a live history holds when the policy is asked at
// that step, and its actions are the commands evaluation then reaches.
#include "policy/clock.h"

#include <gtest/gtest.h>

#include "policy/batches.h"

namespace lookat::policy {
namespace {

PolicyConfig clocked(int n_obs, int horizon, int n_action, int stride) {
  PolicyConfig c;
  c.n_obs_steps = n_obs;
  c.horizon = horizon;
  c.n_action_steps = n_action;
  c.frame_stride = stride;
  return c;
}

TEST(PolicyClock, TrainingWindowsHoldWhatAnEvaluationSees) {
  const long length = 60;  // control steps of the episode; frame t is "t"
  for (const PolicyConfig& c : {clocked(2, 16, 8, 1), clocked(2, 16, 8, 3), clocked(3, 12, 4, 2), clocked(1, 8, 8, 5)}) {
    const PolicyClock clock(c);
    SCOPED_TRACE("n_obs " + std::to_string(c.n_obs_steps) + ", stride " + std::to_string(c.frame_stride));
    // An evaluation: a policy frame every stride steps, a chunk when the last has run out.
    ObservationHistory<long> history(clock);
    long next_chunk = 0;
    int chunks = 0;
    for (long t = 0; t < length; ++t) {
      if (!clock.is_policy_frame(t)) {
        EXPECT_NE(t % c.frame_stride, 0);
        continue;
      }
      history.push(t);
      if (t != next_chunk) continue;
      ++chunks;
      next_chunk = t + clock.offset(clock.executed_actions());
      // The training window whose last observation is this frame.
      const long start = t - clock.offset(c.n_obs_steps - 1);
      const std::vector<long> seen = history.frames();
      ASSERT_EQ(seen.size(), static_cast<size_t>(c.n_obs_steps));
      for (int k = 0; k < c.n_obs_steps; ++k) {
        EXPECT_EQ(PolicyClock::padded(start + clock.offset(k), length), seen[k]) << "t " << t << ", k " << k;
      }
      // Action j, executed from step t + j * stride, is reached at that
      // stride's last step: the command recorded there is what it learnt.
      for (int j = 0; j < clock.executed_actions(); ++j) {
        const long reached = t + clock.offset(j) + c.frame_stride - 1;
        if (reached >= length) break;
        EXPECT_EQ(PolicyClock::padded(start + clock.offset(clock.first_executed_action() + j) + clock.action_delay(),
                                      length),
                  reached)
            << "t " << t << ", action " << j;
      }
      EXPECT_GE(start, clock.first_window_start());
      if (t + clock.offset(c.horizon - c.n_obs_steps) < length) {
        EXPECT_LE(start, clock.last_window_start(length));
      }
    }
    EXPECT_GT(chunks, 1);
  }
}

TEST(PolicyClock, AHistoryStartsWithItsFirstFrameRepeated) {
  const PolicyClock clock(clocked(3, 16, 8, 1));
  ObservationHistory<int> history(clock);
  history.push(7);
  EXPECT_EQ(history.frames(), (std::vector<int>{7, 7, 7}));
  history.push(8);
  EXPECT_EQ(history.frames(), (std::vector<int>{7, 7, 8}));
  for (int i = 9; i <= 11; ++i) history.push(i);
  EXPECT_EQ(history.frames(), (std::vector<int>{9, 10, 11}));
}

TEST(PolicyClock, WindowsStartBeforeTheEpisodeAndEndWhereItsActionsDo) {
  Corpus corpus;
  corpus.episodes = {{0, 40}, {40, 45}};  // a 40-step episode and a 5-step one
  const std::vector<Window> windows = make_windows(corpus, clocked(2, 16, 8, 1));
  // 40 steps: starts -1 .. 40 - 1 - (16 - 8) = 31; 5 steps: only the first start, -1.
  ASSERT_EQ(windows.size(), 33u + 1u);
  EXPECT_EQ(windows.front().start, -1);
  EXPECT_EQ(windows[32].start, 31);
  EXPECT_EQ(windows.back().episode_begin, 40);
  EXPECT_EQ(windows.back().start, -1);
  const std::vector<Window> strided = make_windows(corpus, clocked(2, 16, 8, 3));
  EXPECT_EQ(strided.front().start, -3);
  EXPECT_EQ(strided[0].episode_end, 40);
}

}  // namespace
}  // namespace lookat::policy
