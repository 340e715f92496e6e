// Intervals for success rates: Wilson's for one rate, Newcombe's for the
// difference of two rates measured on the same seeds (paired rollouts), a
// t-interval over training runs, and Spearman's rank correlation with its
// interval: what the study's claims and reports, and eval's summaries, compute.
#pragma once

#include <cmath>
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

namespace lookat::base {

/// \brief Wilson's score interval for k successes in n trials (z = 1.96: 95 %);
/// [0, 1] for n = 0.
std::pair<double, double> wilson_interval(int successes, int trials, double z = 1.96);

/// A difference of success rates with its 95 % interval.
struct Difference {
  double estimate = 0, low = 0, high = 0;
  int n = 0;  ///< paired seeds, or training runs for a run-level difference
};

/// \brief Success of a minus success of b over the seeds both were evaluated
/// on, with Newcombe's hybrid score interval for paired proportions (his
/// method 10: Wilson's interval of each rate, combined with the correlation
/// of the pairs). n = 0 where they share no seed.
Difference paired_difference(const std::map<std::uint64_t, bool>& a, const std::map<std::uint64_t, bool>& b);

struct MeanSd {
  double mean = 0, sd = 0;
  int n = 0;
};
/// \brief The mean and the sample standard deviation (n - 1 in the
/// denominator) of values; sd is 0 for fewer than two, both are 0 for none.
MeanSd mean_and_sample_sd(const std::vector<double>& values);

/// \brief Mean success of a's training runs minus mean success of b's, with
/// a 95 % percentile interval from a two-level bootstrap: each cell's runs
/// resampled with replacement, independently (no run of a is set beside a
/// particular run of b), then the seeds, once for both cells (every run was
/// evaluated on the same seeds). Uses the seeds common to every run; n is the
/// number of runs of the smaller cell. Deterministic: `resamples` draws from
/// a generator seeded by `seed`. With three runs a cell has only ten distinct
/// resamples of its runs, and the bootstrap's spread of a mean of n runs is
/// (n - 1) / n of the unbiased one: the interval is narrower than the truth
/// when the runs differ (docs/study.md).
Difference hierarchical_bootstrap_difference(const std::vector<std::map<std::uint64_t, bool>>& runs_a,
                                             const std::vector<std::map<std::uint64_t, bool>>& runs_b,
                                             int resamples = 10000, std::uint64_t seed = 1);

/// \brief A 95 % interval for Spearman's rho over n pairs: Fisher's z with
/// Bonett and Wright's standard error sqrt((1 + rho^2 / 2) / (n - 3)); [-1, 1]
/// for n <= 3 or a NaN rho.
std::pair<double, double> spearman_interval(double rho, int n);

/// \brief Spearman's rank correlation (ties, values equal within a relative
/// 1e-9, get their mean rank); NaN when
/// either side is constant or there are fewer than 3 pairs.
double spearman(const std::vector<double>& a, const std::vector<double>& b);

/// Spearman's ρ over n pairs with its 95 % interval (spearman_interval:
/// Fisher's z); rho is NaN where spearman's is, and then [low, high] = [-1, 1].
struct RankCorrelation {
  double rho = NAN, low = -1, high = 1;
  int n = 0;
};
RankCorrelation spearman_with_interval(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace lookat::base
