// The statistics every report and summary quotes, against published values.
#include "base/statistics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <tuple>

namespace lookat::base {
namespace {

TEST(Spearman, MatchesKnownValuesAndIsUndefinedForConstants) {
  // scipy.stats.spearmanr([1, 2, 3, 4, 5], [5, 6, 7, 8, 7]): ties share their mean rank
  EXPECT_NEAR(spearman({1, 2, 3, 4, 5}, {5, 6, 7, 8, 7}), 0.8207826816681233, 1e-12);
  EXPECT_NEAR(spearman({0.1, 0.5, 0.9}, {3, 2, 1}), -1.0, 1e-12);
  EXPECT_TRUE(std::isnan(spearman({0.5, 0.5, 0.5}, {1, 2, 3})));
  EXPECT_TRUE(std::isnan(spearman({1, 2}, {1, 2})));
}

TEST(Spearman, ValuesEqualUpToRoundingAreTied) {
  // A rate summed over runs as 0.8600000000000001 ties another 0.86: both get rank 2.5, as
  // scipy.stats.spearmanr([0.5, 0.86, 0.86, 0.9], [1, 3, 2, 4]) = 0.9486832980505138.
  EXPECT_NEAR(spearman({0.5, 0.86, 0.8600000000000001, 0.9}, {1, 3, 2, 4}), 0.9486832980505138, 1e-12);
  EXPECT_NEAR(spearman({0.5, 0.8600000000000001, 0.86, 0.9}, {1, 3, 2, 4}), 0.9486832980505138, 1e-12);
  EXPECT_NEAR(spearman({0.5, 0.86, 0.87, 0.9}, {1, 3, 2, 4}), 0.8, 1e-12);  // a real difference is no tie
}

TEST(Wilson, MatchesKnownValues) {
  auto [lo, hi] = wilson_interval(92, 100);
  EXPECT_NEAR(lo, 0.8500, 5e-4);
  EXPECT_NEAR(hi, 0.9589, 5e-4);
  std::tie(lo, hi) = wilson_interval(0, 20);
  EXPECT_EQ(lo, 0.0);
  EXPECT_NEAR(hi, 0.1611, 5e-4);
  std::tie(lo, hi) = wilson_interval(20, 20);
  EXPECT_NEAR(lo, 0.8389, 5e-4);
  EXPECT_NEAR(hi, 1.0, 1e-12);
  std::tie(lo, hi) = wilson_interval(5, 10);
  EXPECT_NEAR(lo, 0.2366, 5e-4);
  EXPECT_NEAR(hi, 0.7634, 5e-4);
}

// Newcombe's (1998) first worked example, 36 / 12 / 2 / 0 of 50 pairs: his
// method 10 gives 0.0569 to 0.3404 for a difference of 0.20.
TEST(Statistics, PairedDifferenceIsNewcombesInterval) {
  std::map<std::uint64_t, bool> a, b;
  std::uint64_t seed = 0;
  const auto add = [&](int n, bool in_a, bool in_b) {
    for (int i = 0; i < n; ++i, ++seed) {
      a[seed] = in_a;
      b[seed] = in_b;
    }
  };
  add(36, true, true);
  add(12, true, false);
  add(2, false, true);
  b[999] = true;  // a seed only one side has is left out
  const Difference d = paired_difference(a, b);
  EXPECT_EQ(d.n, 50);
  EXPECT_NEAR(d.estimate, 0.20, 1e-12);
  EXPECT_NEAR(d.low, 0.0569, 5e-4);
  EXPECT_NEAR(d.high, 0.3404, 5e-4);
  // The same outcomes give a difference of 0, inside its interval.
  const Difference same = paired_difference(a, a);
  EXPECT_EQ(same.estimate, 0.0);
  EXPECT_LE(same.low, 0.0);
  EXPECT_GE(same.high, 0.0);
  EXPECT_EQ(paired_difference(a, {}).n, 0);
  const auto [low, high] = spearman_interval(0.0, 7);
  EXPECT_NEAR(high, std::tanh(1.96 / 2), 1e-12);
  EXPECT_NEAR(low, -high, 1e-12);
  EXPECT_EQ(spearman_interval(0.9, 3), std::pair(-1.0, 1.0));
}

// Runs of a cell: `rates` is each run's success rate over seeds 0..99, the
// successes on the first seeds.
std::vector<std::map<std::uint64_t, bool>> runs_with(std::initializer_list<double> rates) {
  std::vector<std::map<std::uint64_t, bool>> runs;
  for (double rate : rates) {
    std::map<std::uint64_t, bool> run;
    for (std::uint64_t s = 0; s < 100; ++s) run[s] = s < rate * 100;
    runs.push_back(run);
  }
  return runs;
}

TEST(Statistics, StandardDeviationIsTheSampleOne) {
  const MeanSd m = mean_and_sample_sd({2, 4, 4, 4, 5, 5, 7, 9});
  EXPECT_EQ(m.n, 8);
  EXPECT_NEAR(m.mean, 5.0, 1e-12);
  EXPECT_NEAR(m.sd, std::sqrt(32.0 / 7.0), 1e-12);  // the population SD would be 2
  EXPECT_EQ(mean_and_sample_sd({3}).sd, 0.0);
  EXPECT_EQ(mean_and_sample_sd({}).n, 0);
}

TEST(Statistics, HierarchicalBootstrapComparesMeansOverRunsWithoutPairingThem) {
  const auto steady = runs_with({0.6, 0.6, 0.6});
  const auto spread = runs_with({0.2, 0.6, 1.0});
  const auto other = runs_with({0.4, 0.4, 0.4});
  const Difference d = hierarchical_bootstrap_difference(steady, other);
  EXPECT_NEAR(d.estimate, 0.2, 1e-12);
  EXPECT_EQ(d.n, 3);
  EXPECT_GT(d.low, 0.0);
  EXPECT_LT(d.low, 0.2);
  EXPECT_GT(d.high, 0.2);
  // The same mean with runs that disagree: the interval widens by the spread between runs.
  const Difference wide = hierarchical_bootstrap_difference(spread, other);
  EXPECT_NEAR(wide.estimate, 0.2, 1e-12);
  EXPECT_GT(wide.high - wide.low, 2 * (d.high - d.low));
  EXPECT_LT(wide.low, 0.0);
  // Which run comes first changes nothing, to the last bit.
  const auto reordered = runs_with({1.0, 0.2, 0.6});
  const Difference again = hierarchical_bootstrap_difference(reordered, other);
  EXPECT_EQ(again.low, wide.low);
  EXPECT_EQ(again.high, wide.high);
  // Cells of different run counts compare; a seed missing from one run is left out.
  auto one_run = runs_with({0.4});
  one_run[0].erase(99);
  const Difference uneven = hierarchical_bootstrap_difference(steady, one_run);
  EXPECT_EQ(uneven.n, 1);
  EXPECT_NEAR(uneven.estimate, 20.0 / 99.0, 1e-12);  // seeds 0..98: 60 against 40
  EXPECT_EQ(hierarchical_bootstrap_difference({}, other).n, 0);
}

}  // namespace
}  // namespace lookat::base
