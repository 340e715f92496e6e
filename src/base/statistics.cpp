#include "base/statistics.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <tuple>

namespace lookat::base {
namespace {

std::vector<double> ranks(const std::vector<double>& v) {
  std::vector<size_t> order(v.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return v[a] < v[b]; });
  std::vector<double> r(v.size());
  for (size_t i = 0; i < order.size();) {
    size_t j = i;
    // Equal up to rounding (a rate summed as 0.8600000000000001 ties 0.86): the values lookat ranks are
    // rates and HFC, far coarser than 1e-9.
    while (j + 1 < order.size() && v[order[j + 1]] - v[order[i]] <= 1e-9 * std::max(1.0, std::abs(v[order[i]]))) ++j;
    for (size_t k = i; k <= j; ++k) r[order[k]] = 0.5 * (i + j) + 1;  // ties share their mean rank
    i = j + 1;
  }
  return r;
}

}  // namespace


std::pair<double, double> wilson_interval(int k, int n, double z) {
  if (n <= 0) return {0.0, 1.0};
  const double p = static_cast<double>(k) / n, z2 = z * z;
  const double denominator = 1.0 + z2 / n;
  const double centre = (p + z2 / (2.0 * n)) / denominator;
  const double half = z * std::sqrt(p * (1.0 - p) / n + z2 / (4.0 * n * n)) / denominator;
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

Difference paired_difference(const std::map<std::uint64_t, bool>& a, const std::map<std::uint64_t, bool>& b) {
  int both = 0, only_a = 0, only_b = 0, neither = 0;
  for (const auto& [seed, success_a] : a) {
    const auto other = b.find(seed);
    if (other == b.end()) continue;
    const bool success_b = other->second;
    (success_a ? (success_b ? both : only_a) : (success_b ? only_b : neither))++;
  }
  Difference d;
  d.n = both + only_a + only_b + neither;
  if (d.n == 0) return d;
  const double n = d.n;
  const double p1 = (both + only_a) / n, p2 = (both + only_b) / n;
  const auto [l1, u1] = wilson_interval(both + only_a, d.n);
  const auto [l2, u2] = wilson_interval(both + only_b, d.n);
  const double margins = double(both + only_a) * (only_b + neither) * (both + only_b) * (only_a + neither);
  const double phi = margins > 0 ? (double(both) * neither - double(only_a) * only_b) / std::sqrt(margins) : 0.0;
  d.estimate = p1 - p2;
  d.low = d.estimate - std::sqrt(std::max(0.0, (p1 - l1) * (p1 - l1) - 2 * phi * (p1 - l1) * (u2 - p2) + (u2 - p2) * (u2 - p2)));
  d.high = d.estimate + std::sqrt(std::max(0.0, (u1 - p1) * (u1 - p1) - 2 * phi * (u1 - p1) * (p2 - l2) + (p2 - l2) * (p2 - l2)));
  return d;
}

MeanSd mean_and_sample_sd(const std::vector<double>& values) {
  MeanSd m;
  m.n = static_cast<int>(values.size());
  if (m.n == 0) return m;
  m.mean = std::accumulate(values.begin(), values.end(), 0.0) / m.n;
  if (m.n < 2) return m;
  double squares = 0;
  for (double v : values) squares += (v - m.mean) * (v - m.mean);
  m.sd = std::sqrt(squares / (m.n - 1));
  return m;
}

Difference hierarchical_bootstrap_difference(const std::vector<std::map<std::uint64_t, bool>>& runs_a,
                                             const std::vector<std::map<std::uint64_t, bool>>& runs_b, int resamples,
                                             std::uint64_t seed) {
  Difference d;
  if (runs_a.empty() || runs_b.empty() || resamples < 1) return d;
  std::vector<std::uint64_t> seeds;
  for (const auto& entry : runs_a.front()) {
    const std::uint64_t s = entry.first;  // a named copy: clang 14 cannot capture a structured binding
    const auto in = [s](const std::map<std::uint64_t, bool>& run) { return run.count(s) > 0; };
    if (std::all_of(runs_a.begin(), runs_a.end(), in) && std::all_of(runs_b.begin(), runs_b.end(), in)) seeds.push_back(s);
  }
  if (seeds.empty()) return d;
  // Success as 0/1 by run and seed index.
  const auto table = [&](const std::vector<std::map<std::uint64_t, bool>>& runs) {
    std::vector<std::vector<double>> t;
    for (const auto& run : runs) {
      std::vector<double> row;
      for (std::uint64_t s : seeds) row.push_back(run.at(s) ? 1.0 : 0.0);
      t.push_back(std::move(row));
    }
    return t;
  };
  // In a canonical order, so that the order the runs come in (which run is
  // "first") changes no draw.
  std::vector<std::vector<double>> a = table(runs_a), b = table(runs_b);
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  const size_t n_seeds = seeds.size();
  const auto mean_success = [&](const std::vector<std::vector<double>>& t, const std::vector<size_t>& runs,
                                const std::vector<double>& seed_weight) {
    double sum = 0;
    for (size_t r : runs) {
      for (size_t i = 0; i < n_seeds; ++i) sum += seed_weight[i] * t[r][i];
    }
    return sum / (static_cast<double>(runs.size()) * static_cast<double>(n_seeds));
  };
  const auto all = [](size_t n) {
    std::vector<size_t> v(n);
    std::iota(v.begin(), v.end(), size_t{0});
    return v;
  };
  d.estimate = mean_success(a, all(a.size()), std::vector<double>(n_seeds, 1.0)) -
               mean_success(b, all(b.size()), std::vector<double>(n_seeds, 1.0));
  d.n = static_cast<int>(std::min(a.size(), b.size()));
  // rng() % k: the bias is k / 2^64, and unlike the standard distributions it
  // draws the same numbers with every standard library.
  std::mt19937_64 rng(seed);
  std::vector<double> draws(static_cast<size_t>(resamples));
  std::vector<size_t> pick_a(a.size()), pick_b(b.size());
  std::vector<double> weight(n_seeds);
  for (double& draw : draws) {
    for (size_t& r : pick_a) r = rng() % a.size();
    for (size_t& r : pick_b) r = rng() % b.size();
    std::fill(weight.begin(), weight.end(), 0.0);
    for (size_t i = 0; i < n_seeds; ++i) weight[rng() % n_seeds] += 1.0;
    draw = mean_success(a, pick_a, weight) - mean_success(b, pick_b, weight);
  }
  std::sort(draws.begin(), draws.end());
  const auto quantile = [&](double q) {
    const double position = q * (draws.size() - 1);
    const size_t below = static_cast<size_t>(std::floor(position));
    const size_t above = std::min(below + 1, draws.size() - 1);
    return draws[below] + (position - below) * (draws[above] - draws[below]);
  };
  d.low = quantile(0.025);
  d.high = quantile(0.975);
  return d;
}

std::pair<double, double> spearman_interval(double rho, int n) {
  if (n <= 3 || !std::isfinite(rho)) return {-1.0, 1.0};
  const double r = std::clamp(rho, -0.999999, 0.999999);
  const double se = std::sqrt((1.0 + r * r / 2.0) / (n - 3));
  return {std::tanh(std::atanh(r) - 1.96 * se), std::tanh(std::atanh(r) + 1.96 * se)};
}

double spearman(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size() || a.size() < 3) return NAN;
  const std::vector<double> ra = ranks(a), rb = ranks(b);
  const double n = static_cast<double>(a.size());
  const double ma = std::accumulate(ra.begin(), ra.end(), 0.0) / n, mb = std::accumulate(rb.begin(), rb.end(), 0.0) / n;
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < ra.size(); ++i) {
    sab += (ra[i] - ma) * (rb[i] - mb);
    saa += (ra[i] - ma) * (ra[i] - ma);
    sbb += (rb[i] - mb) * (rb[i] - mb);
  }
  if (saa == 0 || sbb == 0) return NAN;
  return sab / std::sqrt(saa * sbb);
}

RankCorrelation spearman_with_interval(const std::vector<double>& a, const std::vector<double>& b) {
  RankCorrelation r;
  r.n = static_cast<int>(a.size());
  r.rho = spearman(a, b);
  if (std::isfinite(r.rho)) std::tie(r.low, r.high) = spearman_interval(r.rho, r.n);
  return r;
}

}  // namespace lookat::base
