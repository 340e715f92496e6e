// The paper's claims about the spaces, tested on a study's rollouts: for each
// task, the differences the paper asserts (look-at over end-effector, Euler
// over quaternion over axis-angle, C-space last, look-at first to learn) with
// 95 % intervals, and the rank correlations of success with HFC and with
// dimension; each with a verdict.
#pragma once

#include <string>
#include <vector>

#include "analysis/report.h"
#include "base/statistics.h"

namespace lookat::analysis {

/// holds: the interval excludes 0 in the paper's direction; contradicted: it
/// excludes 0 the other way; not_shown: it contains 0.
enum class Verdict { holds, contradicted, not_shown };
std::string to_string(Verdict verdict);
Verdict verdict_of(const base::Difference& difference);

struct Claim {
  std::string task;
  std::string claim;       ///< "look-at beats end-effector (Euler)"
  std::string comparison;  ///< "L_E - E_E", "rho(success, HFC)"
  /// How the interval was made: "paired seeds (Newcombe)", "bootstrap over 3 and 3 training runs, then seeds",
  /// "Spearman, n = 7 (Fisher z)".
  std::string interval;
  base::Difference difference;   ///< in the paper's direction a positive one holds (negated for correlations)
  double shown = 0, shown_low = 0, shown_high = 0;  ///< as the table shows it: the difference, or rho itself
  Verdict verdict = Verdict::not_shown;
};

/// \brief The claims a task's finished cells can test (a claim needs its
/// spaces' test evaluations; the first-evaluation claim their curves). A
/// difference of two cells is the difference of their mean success over
/// their training runs, with the interval of a bootstrap over runs and then
/// seeds (base::hierarchical_bootstrap_difference), where either has 2 or more
/// runs with a test evaluation: it sets no run of one cell beside a
/// particular run of the other. Where both have one, the paired difference
/// on the test seeds (Newcombe's interval), which leaves the spread between
/// training runs out.
std::vector<Claim> test_claims(const TaskResult& task);

}  // namespace lookat::analysis
