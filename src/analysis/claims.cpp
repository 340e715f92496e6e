#include "analysis/claims.h"

#include <algorithm>
#include <cmath>

#include "robot/mjcf.h"

namespace lookat::analysis {
namespace {

// A task's cell of a space through the moving camera, its rotations in each
// arm's mount frame (the paper's cells).
const CellResult* cell_in(const TaskResult& t, const std::string& space) {
  for (const CellResult& c : t.cells) {
    if (c.space == space && c.camera == robot::mjcf::kEgoCamera && c.rotation_frame == spaces::kDefaultRotationFrameName) return &c;
  }
  return nullptr;
}

bool has_outcomes(const std::optional<EvalPoint>& e) { return e && !e->outcomes.empty(); }

// A cell's test evaluations, one a training run, in seed order: the first, then the further ones.
std::vector<const EvalPoint*> run_tests(const CellResult& c) {
  std::vector<const EvalPoint*> out;
  if (!has_outcomes(c.test)) return out;
  out.push_back(&*c.test);
  for (const TrainingRun& r : c.further_runs) {
    if (has_outcomes(r.test)) out.push_back(&*r.test);
  }
  return out;
}

struct Compared {
  base::Difference difference;
  std::string interval;
};

// Success of a minus success of b at their chosen checkpoints (see test_claims).
std::optional<Compared> compare(const CellResult& a, const CellResult& b) {
  const std::vector<const EvalPoint*> ra = run_tests(a), rb = run_tests(b);
  if (ra.empty() || rb.empty()) return std::nullopt;
  if (ra.size() >= 2 || rb.size() >= 2) {
    const auto outcomes = [](const std::vector<const EvalPoint*>& runs) {
      std::vector<std::map<std::uint64_t, bool>> out;
      for (const EvalPoint* e : runs) out.push_back(e->outcomes);
      return out;
    };
    const base::Difference d = base::hierarchical_bootstrap_difference(outcomes(ra), outcomes(rb));
    if (d.n == 0) return std::nullopt;
    return Compared{d, "bootstrap over " + std::to_string(ra.size()) + " and " + std::to_string(rb.size()) +
                           " training runs, then seeds"};
  }
  const base::Difference d = base::paired_difference(ra[0]->outcomes, rb[0]->outcomes);
  if (d.n == 0) return std::nullopt;
  return Compared{d, "paired seeds, " + std::to_string(d.n) + " (Newcombe)"};
}

// At the first evaluation of the curve, first runs only.
std::optional<Compared> compare_first(const CellResult& a, const CellResult& b) {
  if (a.evals.empty() || b.evals.empty() || a.evals.front().epoch != b.evals.front().epoch) return std::nullopt;
  const base::Difference d = base::paired_difference(a.evals.front().outcomes, b.evals.front().outcomes);
  if (d.n == 0) return std::nullopt;
  return Compared{d, "paired seeds, " + std::to_string(d.n) + " (Newcombe), epoch " + std::to_string(a.evals.front().epoch)};
}

Claim claim_of(const std::string& task, const std::string& what, const std::string& comparison, const Compared& c) {
  Claim out{task, what, comparison, c.interval, c.difference};
  out.shown = c.difference.estimate;
  out.shown_low = c.difference.low;
  out.shown_high = c.difference.high;
  out.verdict = verdict_of(c.difference);
  return out;
}

// The test success a cell's correlation uses: the mean over its training runs.
double mean_success(const CellResult& c) {
  if (const std::optional<SeedSpread> s = seed_spread(c)) return s->mean;
  return c.test->success;
}

}  // namespace

std::string to_string(Verdict v) {
  switch (v) {
    case Verdict::holds: return "holds";
    case Verdict::contradicted: return "contradicted";
    case Verdict::not_shown: break;
  }
  return "not shown";
}

Verdict verdict_of(const base::Difference& d) {
  if (d.low > 0) return Verdict::holds;
  if (d.high < 0) return Verdict::contradicted;
  return Verdict::not_shown;
}

std::vector<Claim> test_claims(const TaskResult& t) {
  std::vector<Claim> out;
  struct Rotation {
    const char *name, *suffix;
  };
  const Rotation rotations[] = {{"Euler", "E"}, {"quaternion", "Q"}, {"axis-angle", "AA"}};
  const auto pair = [&](const std::string& a, const std::string& b, const std::string& what, bool first_evaluation) {
    const CellResult *ca = cell_in(t, a), *cb = cell_in(t, b);
    if (!ca || !cb) return;
    const std::optional<Compared> c = first_evaluation ? compare_first(*ca, *cb) : compare(*ca, *cb);
    if (c) out.push_back(claim_of(t.task, what, a + " − " + b, *c));
  };
  for (const Rotation& r : rotations) {
    pair(std::string("L_") + r.suffix, std::string("E_") + r.suffix, std::string("look-at beats end-effector (") + r.name + ")", false);
  }
  for (const char* family : {"E", "L"}) {
    const std::string f = family, name = f == "E" ? "end-effector" : "look-at";
    pair(f + "_E", f + "_Q", "Euler beats quaternion (" + name + ")", false);
    pair(f + "_Q", f + "_AA", "quaternion beats axis-angle (" + name + ")", false);
  }
  // C-space last: every other space beats it; the table shows the weakest pair.
  if (const CellResult* c = cell_in(t, "C")) {
    std::vector<Claim> pairs;
    for (const char* other : {"E_E", "E_Q", "E_AA", "L_E", "L_Q", "L_AA"}) {
      const CellResult* x = cell_in(t, other);
      if (!x) continue;
      if (const std::optional<Compared> d = compare(*x, *c)) pairs.push_back(claim_of(t.task, "", std::string(other) + " − C", *d));
    }
    if (!pairs.empty()) {
      const auto weakest = std::min_element(pairs.begin(), pairs.end(), [](const Claim& a, const Claim& b) {
        return a.difference.low < b.difference.low;
      });
      Claim all = *weakest;
      const auto count = [&](Verdict v) { return std::count_if(pairs.begin(), pairs.end(), [&](const Claim& p) { return p.verdict == v; }); };
      all.claim = "C-space is worst (" + std::to_string(count(Verdict::holds)) + " of " + std::to_string(pairs.size()) +
                  " pairs hold)";
      all.comparison = "weakest: " + weakest->comparison;
      all.verdict = count(Verdict::contradicted) > 0             ? Verdict::contradicted
                    : count(Verdict::holds) == std::ssize(pairs) ? Verdict::holds
                                                                 : Verdict::not_shown;
      out.push_back(all);
    }
  }
  for (const Rotation& r : rotations) {
    pair(std::string("L_") + r.suffix, std::string("E_") + r.suffix,
         std::string("look-at learns faster (") + r.name + ", first evaluation)", true);
  }
  // Success against HFC and against dimension, over the paper's spaces.
  std::vector<double> success, hfc, dim;
  for (const char* space : {"C", "E_E", "E_Q", "E_AA", "L_E", "L_Q", "L_AA"}) {
    const CellResult* c = cell_in(t, space);
    if (!c || !c->test || !std::isfinite(c->hfc)) continue;
    success.push_back(mean_success(*c));
    hfc.push_back(c->hfc);
    dim.push_back(c->dim);
  }
  const auto correlation = [&](const std::vector<double>& x, const std::string& what, const std::string& of) {
    const base::RankCorrelation r = base::spearman_with_interval(success, x);
    if (!std::isfinite(r.rho)) return;
    Claim c{t.task, what, "ρ(success, " + of + ")", "Spearman over " + std::to_string(r.n) + " spaces (Fisher z)",
            {-r.rho, -r.high, -r.low, r.n}};
    c.shown = r.rho;
    c.shown_low = r.low;
    c.shown_high = r.high;
    c.verdict = verdict_of(c.difference);
    out.push_back(c);
  };
  // The paper: success follows low HFC more than low dimension. Two rows, as
  // seven spaces cannot compare two correlations with each other.
  correlation(hfc, "success falls as HFC rises", "HFC");
  correlation(dim, "success falls as the dimension rises (the paper: less than with HFC)", "dimension");
  return out;
}

}  // namespace lookat::analysis
