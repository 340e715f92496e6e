// The recent rate behind every progress line's ETA (cli/progress.h).
#include <gtest/gtest.h>

#include <cmath>

#include "cli/progress.h"

namespace lookat::cli {
namespace {

TEST(RecentRate, EqualsTheMeanRateWhileTheJobIsYoungerThanItsWindow) {
  RecentRate r(600);
  for (int t = 1; t <= 300; ++t) r.add(t, 2.0 * t);
  EXPECT_DOUBLE_EQ(r.rate(300, 600), 2.0);
  EXPECT_TRUE(std::isnan(RecentRate(600).rate(0.5, 1)));  // under a second says nothing
}

TEST(RecentRate, ForgetsASlowStartThatTheMeanRateCarries) {
  // An hour at 1 item a minute (a stage beside a build), then 4 hours at 1 a second.
  RecentRate r(600);
  double done = 0;
  for (int t = 60; t <= 3600; t += 60) r.add(t, done += 1);
  for (int t = 3601; t <= 5 * 3600; ++t) r.add(t, done += 1);
  const double t_now = 5 * 3600;
  EXPECT_NEAR(r.rate(t_now, done), 1.0, 1e-9);  // the last quarter (75 min) is all fast work
  EXPECT_LT(done / t_now, 0.81);                // the mean rate still remembers the start
}

TEST(RecentRate, AStallLowersTheRateInsteadOfFreezingIt) {
  RecentRate r(600);
  for (int t = 1; t <= 1200; ++t) r.add(t, t);
  EXPECT_NEAR(r.rate(1200, 1200), 1.0, 1e-9);
  // Nothing done for ten minutes: the window (600 s) holds no work.
  EXPECT_NEAR(r.rate(1800, 1200), 0.0, 1e-9);
}

TEST(RecentRate, StepwiseWorkIsMeasuredFromTheStepBeforeTheWindow) {
  // One step of 10 units every 150 s (an epoch); the window's start falls
  // between steps, so the rate runs from the step before it: between 10 / 150
  // just after a step and a step's share less just before the next.
  RecentRate r(600);
  for (int t = 150; t <= 3000; t += 150) r.add(t, 10.0 * t / 150);
  const double rate_after_step = r.rate(3000, 200);
  const double rate_before_next = r.rate(3149, 200);
  EXPECT_NEAR(rate_after_step, 10.0 / 150, 1e-9);
  EXPECT_LT(rate_before_next, rate_after_step);
  EXPECT_GT(rate_before_next, 0.75 * rate_after_step);
}

}  // namespace
}  // namespace lookat::cli
