// How the report and its web page write a rate or a difference with its 95 %
// interval, and the difference an ablation makes: one form for both.
#pragma once

#include <string>

#include "analysis/report.h"
#include "base/statistics.h"
#include "base/number_text.h"

namespace lookat::analysis {

/// \brief "0.64 [0.50, 0.76]": a success rate and its interval.
inline std::string success_text(const EvalPoint& e) {
  return base::fixed(e.success, 2) + " [" + base::fixed(e.ci_low, 2) + ", " + base::fixed(e.ci_high, 2) + "]";
}

/// \brief "+0.38 [0.18, 0.54]": a signed estimate and its interval.
inline std::string signed_interval(double estimate, double low, double high) {
  return (estimate >= 0 ? "+" : "") + base::fixed(estimate, 2) + " [" + base::fixed(low, 2) + ", " +
         base::fixed(high, 2) + "]";
}
inline std::string signed_interval(const base::Difference& d) { return signed_interval(d.estimate, d.low, d.high); }

/// \brief An ablation's success minus the cell's own, on the seeds both ran (Newcombe's paired interval).
inline base::Difference ablation_difference(const EvalPoint& own, const EvalPoint& ablated) {
  return base::paired_difference(ablated.outcomes, own.outcomes);
}

}  // namespace lookat::analysis
