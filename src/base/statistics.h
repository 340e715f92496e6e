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

/// \brief The mean of per-run differences with Student's t-interval over the
/// runs (n - 1 degrees of freedom): each run's difference carries both the
/// rollouts' noise and the spread between training runs. Needs 2 or more.
Difference mean_over_runs(const std::vector<double>& differences);

/// \brief The two-sided 97.5 % quantile of Student's t with df degrees of freedom.
double t_quantile_975(int df);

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
