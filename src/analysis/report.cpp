#include "analysis/report.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <numeric>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "analysis/claims.h"
#include "analysis/interval_text.h"
#include "analysis/pages.h"
#include "analysis/plot.h"
#include "base/statistics.h"
#include "base/atomic_file.h"
#include "base/number_text.h"
#include "robot/mjcf.h"

namespace lookat::analysis {
namespace fs = std::filesystem;
namespace {

using base::fixed;

bool has_duration(const EvalPoint& e) { return e.success > 0; }

/// The chosen checkpoint's test evaluation, the one Table I reports; null
/// while the cell has none (a study still running).
const EvalPoint* final_eval(const TaskResult&, const CellResult& c) { return c.test ? &*c.test : nullptr; }

nlohmann::ordered_json success_json(const EvalPoint& e) {
  return {{"episodes", e.episodes}, {"success_rate", e.success}, {"success_ci95", {e.ci_low, e.ci_high}}};
}

struct TableOneRow {
  const CellResult& cell;
  const EvalPoint& eval;
};

/// Table I's rows of a task: the cells that reached its last epoch, in order.
std::vector<TableOneRow> table_one_rows(const TaskResult& t) {
  std::vector<TableOneRow> rows;
  for (const CellResult& c : t.cells) {
    if (const EvalPoint* last = final_eval(t, c)) rows.push_back({c, *last});
  }
  return rows;
}

struct Best {
  double success = -1, mean = INFINITY, std = INFINITY;
};

Best best_of(const TaskResult& t) {
  Best b;
  for (const auto& [c, e] : table_one_rows(t)) {
    b.success = std::max(b.success, e.success);
    if (has_duration(e)) {
      b.mean = std::min(b.mean, e.duration_mean);
      b.std = std::min(b.std, e.duration_std);
    }
  }
  return b;
}

/// The names whose value is the largest, "A / B" on a tie.
std::string best_names(const std::vector<std::string>& names, const std::vector<double>& values) {
  const double best = *std::max_element(values.begin(), values.end());
  std::string out;
  for (size_t i = 0; i < names.size(); ++i) {
    if (values[i] == best) out += (out.empty() ? "" : " / ") + names[i];
  }
  return out;
}

std::string bold_if(bool best, const std::string& text) { return best ? "**" + text + "**" : text; }

bool any_held(const StudyReport& report) {
  for (const TaskResult& t : report.tasks) {
    for (const CellResult& c : t.cells) {
      if (!c.held.empty()) return true;
    }
  }
  return false;
}

// Whether any cell sees through a camera other than the ego one (a fixed-camera baseline).
bool any_fixed_camera(const StudyReport& report) {
  for (const TaskResult& t : report.tasks) {
    for (const CellResult& c : t.cells) {
      if (c.camera != robot::mjcf::kEgoCamera) return true;
    }
  }
  return false;
}

// Its space, and its rotation frame where it is not the default ("E_E world"):
// one space may have a cell in each frame.
std::string space_in_frame(const CellResult& c) {
  return c.rotation_frame == spaces::kDefaultRotationFrameName ? c.space : c.space + " " + c.rotation_frame;
}

// A cell's name in the report's lists and plots: its space (in its frame), and
// where a study compares cameras, the camera too ("M_E (wrist)"), as one space
// may then have several cells.
std::string cell_label(const CellResult& c, bool cameras) {
  return cameras ? space_in_frame(c) + " (" + c.camera + ")" : space_in_frame(c);
}

// Whether any Table I row has the "target in view" measure (older evaluations do not).
bool any_in_view(const StudyReport& report) {
  for (const TaskResult& t : report.tasks) {
    for (const auto& [c, e] : table_one_rows(t)) {
      if (std::isfinite(e.target_in_view)) return true;
    }
  }
  return false;
}

std::string in_view_text(const EvalPoint& e) { return std::isfinite(e.target_in_view) ? fixed(e.target_in_view, 2) : "-"; }

// "0.12 / 0.40": success with the viewpoint held from the start, then after T.
std::string held_text(const CellResult& c) {
  if (c.held.empty()) return "-";
  std::string out;
  for (const HeldViewpoint& h : c.held) out += (out.empty() ? "" : " / ") + fixed(h.eval.success, 2);
  return out;
}

// JSON's null for a value a cell does not have.
template <class T>
nlohmann::json value_or_null(bool present, const T& value) {
  return present ? nlohmann::json(value) : nlohmann::json();
}

// Wilson's interval of the successes within the paper's episode limit, for
// comparing with the paper's figures; null where the evaluation has no such count.
nlohmann::json within_paper_limit_ci95(const EvalPoint& e) {
  if (!std::isfinite(e.success_paper_limit) || e.episodes <= 0) return nlohmann::json();
  const auto [low, high] = base::wilson_interval(static_cast<int>(std::lround(e.success_paper_limit * e.episodes)), e.episodes);
  return {low, high};
}

// What each range of seeds did, for the report's Seeds section.
std::string seeds_text(const StudySeeds& s) {
  const auto range = [](std::int64_t first, int n) {
    return std::to_string(n) + " seeds from " + std::to_string(first) + " to " + std::to_string(first + n - 1);
  };
  std::string text = s.collection >= 0 ? "Collection: the expert's attempts from seed " + std::to_string(s.collection) +
                                             " (failed attempts are skipped; the dataset holds each episode's seed). "
                                       : "Collection: demonstrations of one's own. ";
  if (s.validated()) {
    return text + "Validation: " + range(s.validation, s.validation_rollouts) +
           ", every checkpoint of the curve: they choose each cell's checkpoint and each task's exported policy. "
           "Test: " + range(s.test, s.test_rollouts) +
           ", each cell's chosen checkpoint once: what Table I and the sections after it report. No seed "
           "serves twice.";
  }
  return text + "Test: " + range(s.test, s.test_rollouts) +
         ", every checkpoint of the curve. This study has no validation seeds (validation_rollouts: 0): Table I is "
         "each cell's last checkpoint, and the best space of each task was chosen on the same test seeds that report "
         "it, so its success is biased upward.";
}

bool any_further_runs(const StudyReport& report) {
  for (const TaskResult& t : report.tasks) {
    for (const CellResult& c : t.cells) {
      if (!c.further_runs.empty()) return true;
    }
  }
  return false;
}

// "0.62 (0.54-0.70), n = 3; pooled 0.62 [0.55, 0.69]"; "-" for a cell trained once.
std::string spread_text(const CellResult& c) {
  const std::optional<SeedSpread> s = seed_spread(c);
  if (!s) return "-";
  return fixed(s->mean, 2) + " (" + fixed(s->min, 2) + "–" + fixed(s->max, 2) + "), n = " + std::to_string(s->runs) +
         "; pooled " + fixed(s->pooled, 2) + " [" + fixed(s->pooled_low, 2) + ", " + fixed(s->pooled_high, 2) + "]";
}

// "8 (0.72)": the chosen epoch and its validation success.
std::string chosen_text(const CellResult& c) {
  return c.chosen ? std::to_string(c.chosen->epoch) + " (" + fixed(c.chosen->success, 2) + ")" : "-";
}

// The task's camera comparison: each cell's success and how often its camera
// saw the target, best first, then the moving camera's best against the best
// fixed one, with whether their intervals overlap.
void write_camera_comparison(std::ostream& md, const TaskResult& t) {
  const std::vector<TableOneRow> rows = table_one_rows(t);
  if (rows.empty()) return;
  std::vector<const TableOneRow*> order;
  for (const TableOneRow& r : rows) order.push_back(&r);
  std::stable_sort(order.begin(), order.end(), [](const TableOneRow* a, const TableOneRow* b) { return a->eval.success > b->eval.success; });
  md << "### " << t.task << "\n\n| Camera | Space | Success rate (95 % CI) | Within 500 steps | Target in view |\n"
     << "|---|---|---|---|---|\n";
  const TableOneRow *moving = nullptr, *fixed_camera = nullptr;
  for (const TableOneRow* r : order) {
    const bool ego = r->cell.camera == robot::mjcf::kEgoCamera;
    const TableOneRow*& best = ego ? moving : fixed_camera;
    if (!best) best = r;
    md << "| " << r->cell.camera << (ego ? " (moving)" : "") << " | " << r->cell.space << " | " << success_text(r->eval)
       << " | " << fixed(r->eval.success_paper_limit, 2) << " | " << in_view_text(r->eval) << " |\n";
  }
  md << "\n";
  if (moving && fixed_camera) {
    const EvalPoint &a = moving->eval, &f = fixed_camera->eval;
    const bool overlap = a.ci_low <= f.ci_high && f.ci_low <= a.ci_high;
    md << "The moving camera's best (" << moving->cell.space << ", " << success_text(a) << ") against the best fixed camera ("
       << fixed_camera->cell.camera << ", " << fixed_camera->cell.space << ", " << success_text(f) << "): "
       << (a.success >= f.success ? "+" : "") << fixed(a.success - f.success, 2) << "; the intervals "
       << (overlap ? "overlap, so this study cannot tell them apart." : "do not overlap.") << "\n\n";
  }
}

// Each training run of a cell with its test evaluation: the first, then the further ones.
nlohmann::ordered_json training_runs_json(const CellResult& c) {
  nlohmann::ordered_json runs = nlohmann::ordered_json::array();
  const auto add = [&](int seed, const std::optional<EvalPoint>& test) {
    if (!test) return;
    nlohmann::ordered_json run = {{"training_seed", seed}, {"chosen_epoch", test->epoch}};
    run.update(success_json(*test));
    runs.push_back(run);
  };
  add(0, c.test);
  for (const TrainingRun& r : c.further_runs) add(r.training_seed, r.test);
  return runs;
}

nlohmann::ordered_json spread_json(const CellResult& c) {
  const std::optional<SeedSpread> s = seed_spread(c);
  if (!s) return nullptr;
  return {{"runs", s->runs},         {"mean", s->mean},
          {"min", s->min},           {"max", s->max},
          {"pooled_episodes", s->episodes}, {"pooled_success_rate", s->pooled},
          {"pooled_ci95", {s->pooled_low, s->pooled_high}}};
}

void write_claims(std::ostream& md, const StudyReport& report) {
  std::vector<Claim> claims;
  for (const TaskResult& t : report.tasks) {
    for (Claim& c : test_claims(t)) claims.push_back(std::move(c));
  }
  if (claims.empty()) return;
  md << "## The paper's claims, tested\n\n"
        "Per task, what the paper asserts about the spaces, tested on this study's test rollouts. A difference is "
        "the success of the first space minus that of the second, at their chosen checkpoints. Where either cell has "
        "several training runs, it is the difference of their mean success over runs, with the 95 % interval of a "
        "bootstrap that resamples each cell's runs and then the test seeds (shared by all runs): it sets no run of "
        "one cell beside a particular run of the other, and it takes in the spread between runs, although with "
        "three runs it understates it (docs/study.md). Where both have one run, it is the paired difference with "
        "Newcombe's interval for paired proportions (the rollouts share their seeds), which leaves the spread "
        "between training runs out. \"Learns faster\" "
        "compares the first evaluation of the curves. The correlations are Spearman's ρ over the task's spaces with "
        "a Fisher-z interval: over seven spaces such an interval seldom excludes 0. A claim holds when its 95 % "
        "interval excludes 0 in the paper's direction, is contradicted when it excludes 0 the other way, and is "
        "not shown otherwise.\n\n"
        "| Task | Claim | Comparison | Estimate (95 % CI) | Interval | Verdict |\n|---|---|---|---|---|---|\n";
  for (const Claim& c : claims) {
    md << "| " << c.task << " | " << c.claim << " | " << c.comparison << " | "
       << signed_interval(c.shown, c.shown_low, c.shown_high) << " | " << c.interval
       << " | " << bold_if(c.verdict != Verdict::not_shown, to_string(c.verdict)) << " |\n";
  }
  md << "\n";
}

// The ablations' columns, in the order of the study's ablations: the image's
// content, who moves the camera, then the held viewpoint.
struct AblationColumn {
  const char* name;
  const char* title;
};
constexpr AblationColumn kAblationColumns[] = {
    {"black_image", "Black image"}, {"other_image", "Another rollout's image"}, {"expert_viewpoint", "Expert viewpoint"},
    {"held_from_start", "Held from the start"}, {"held_after_t", "Held after T"}};

// A cell's ablated evaluations by column name.
std::map<std::string, const EvalPoint*> ablated_by_column(const CellResult& c) {
  std::map<std::string, const EvalPoint*> out;
  for (const AblatedEval& a : c.ablated) out[a.name] = &a.eval;
  for (const HeldViewpoint& h : c.held) out[h.hold_after_s == 0 ? "held_from_start" : "held_after_t"] = &h.eval;
  return out;
}

void write_ablations(std::ostream& md, const StudyReport& report) {
  std::set<std::string> present;
  for (const TaskResult& t : report.tasks) {
    for (const CellResult& c : t.cells) {
      if (!c.test || c.ablated.empty()) continue;
      for (const auto& [name, e] : ablated_by_column(c)) present.insert(name);
    }
  }
  if (present.empty()) return;
  md << "## Ablations: what the camera does for the policy\n\n"
        "Each cell's chosen checkpoint on the same test seeds as Table I, with one thing changed. Each entry is the "
        "success rate, then its difference from the cell's own success with Newcombe's 95 % interval for paired "
        "proportions (the rollouts share their seeds).\n\n"
        "- **Black image**: the policy is shown a black image at every frame; its camera still moves as it commands.\n"
        "- **Another rollout's image**: it is shown what its camera saw at the same step of its own test rollout of "
        "the next seed (another scene), posed again from that rollout's states; its camera still moves as it "
        "commands. A policy that acts on what it sees loses success under these two; one that has learnt the task "
        "from its own arm's state alone keeps it.\n"
        "- **Expert viewpoint**: the camera is moved by the expert's viewpoint rule applied to the live scene "
        "(`lookat eval --viewpoint expert`; docs/policy.md defines the rule) while the policy moves the gripper. An "
        "interval that contains 0 says the policy's own viewpoint served it as well as the expert's rule on these "
        "seeds, to within the interval; one below 0, that its own served it better; one above 0, that the expert's "
        "did.\n"
        "- **Held**: the viewpoint arm stops (from the start, or after T). A stopped camera arm is a state no "
        "demonstration shows, so a loss here cannot separate \"needs what the camera sees\" from \"is out of its "
        "training distribution\"; the two image ablations leave the camera under the policy's command and change "
        "only what it is shown.\n\n";
  md << "| Task | Space | Own |";
  int columns = 0;
  for (const AblationColumn& col : kAblationColumns) {
    if (present.count(col.name)) {
      md << " " << col.title << " |";
      ++columns;
    }
  }
  md << "\n|---|---|---|";
  for (int i = 0; i < columns; ++i) md << "---|";
  md << "\n";
  for (const TaskResult& t : report.tasks) {
    for (const CellResult& c : t.cells) {
      if (!c.test || c.ablated.empty()) continue;
      const auto by_column = ablated_by_column(c);
      md << "| " << t.task << " | " << cell_label(c, c.camera != robot::mjcf::kEgoCamera) << " | " << success_text(*c.test)
         << " |";
      for (const AblationColumn& col : kAblationColumns) {
        if (!present.count(col.name)) continue;
        const auto found = by_column.find(col.name);
        if (found == by_column.end()) {
          md << " - |";
          continue;
        }
        md << " " << fixed(found->second->success, 2) << " (" << signed_interval(ablation_difference(*c.test, *found->second))
           << ") |";
      }
      md << "\n";
    }
  }
  md << "\n";
}

nlohmann::ordered_json ablations_json(const CellResult& c) {
  nlohmann::ordered_json out = nlohmann::ordered_json::object();
  if (!c.test) return out;
  for (const AblatedEval& a : c.ablated) {
    const base::Difference d = ablation_difference(*c.test, a.eval);
    nlohmann::ordered_json entry = success_json(a.eval);
    entry["difference"] = d.estimate;
    entry["difference_ci95"] = {d.low, d.high};
    entry["paired_seeds"] = d.n;
    out[a.name] = entry;
  }
  return out;
}

nlohmann::ordered_json claims_json(const StudyReport& report) {
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (const TaskResult& t : report.tasks) {
    for (const Claim& c : test_claims(t)) {
      out.push_back({{"task", c.task}, {"claim", c.claim}, {"comparison", c.comparison}, {"estimate", c.shown},
                     {"ci95", {c.shown_low, c.shown_high}}, {"interval", c.interval}, {"n", c.difference.n},
                     {"verdict", to_string(c.verdict)}});
    }
  }
  return out;
}

// Table I's cells beside the paper's success for the same task and space,
// and Spearman's rho of the two over the spaces.
struct BesidePaper {
  std::vector<std::string> spaces;
  std::vector<double> ours, paper;
  base::RankCorrelation rho;
};

BesidePaper beside_paper(const TaskResult& t) {
  BesidePaper b;
  for (const auto& [c, e] : table_one_rows(t)) {
    const double p = paper_success(t.task, c.space);
    if (!std::isfinite(p)) continue;
    b.spaces.push_back(c.space);
    b.ours.push_back(e.success);
    b.paper.push_back(p);
  }
  b.rho = base::spearman_with_interval(b.ours, b.paper);
  return b;
}

void write_summary_json(const fs::path& dir, const StudyReport& report) {
  nlohmann::ordered_json cells = nlohmann::ordered_json::array();
  for (const TaskResult& t : report.tasks) {
    for (const auto& [c, e] : table_one_rows(t)) {
      nlohmann::ordered_json held = nlohmann::ordered_json::array();
      for (const HeldViewpoint& h : c.held) held.push_back({{"hold_after_s", h.hold_after_s}, {"success_rate", h.eval.success}});
      const bool validated = report.seeds.validated() && c.chosen;
      cells.push_back({{"task", t.task},
                       {"space", c.space},
                       {"camera", c.camera},
                       {"obs", report.obs},
                       {"epochs", t.epochs},
                       {"chosen_epoch", e.epoch},
                       {"validation", validated ? success_json(*c.chosen) : nlohmann::ordered_json()},
                       {"episodes", e.episodes},
                       {"success_rate", e.success},
                       {"success_ci95", {e.ci_low, e.ci_high}},
                       {"success_rate_within_paper_limit",
                        value_or_null(std::isfinite(e.success_paper_limit), e.success_paper_limit)},
                       {"success_within_paper_limit_ci95", within_paper_limit_ci95(e)},
                       {"duration_mean_steps", value_or_null(has_duration(e), e.duration_mean)},
                       {"visible_fraction", value_or_null(std::isfinite(e.target_in_view), e.target_in_view)},
                       {"viewpoint_ablation", held},
                       {"ablations", ablations_json(c)},
                       {"policy", value_or_null(!c.policy.empty(), c.policy)},
                       {"policy_evaluation", c.policy_eval ? success_json(*c.policy_eval) : nlohmann::ordered_json()},
                       {"training_runs", training_runs_json(c)},
                       {"over_training_seeds", spread_json(c)}});
      // Only where it is not the default, so that studies before the setting keep their summaries.
      if (c.rotation_frame != spaces::kDefaultRotationFrameName) cells.back()["rotation_frame"] = c.rotation_frame;
    }
  }
  nlohmann::ordered_json beside_paper_json = nlohmann::ordered_json::array();
  for (const TaskResult& t : report.tasks) {
    const BesidePaper b = beside_paper(t);
    if (b.ours.empty()) continue;
    beside_paper_json.push_back({{"task", t.task},
                                 {"spaces", b.spaces},
                                 {"spearman_rho", value_or_null(std::isfinite(b.rho.rho), b.rho.rho)},
                                 {"spearman_ci95", {b.rho.low, b.rho.high}},
                                 {"n", b.rho.n}});
  }
  const StudySeeds& seeds = report.seeds;
  const nlohmann::ordered_json summary = {
      {"config", report.config_json.empty() ? nlohmann::ordered_json::object() : nlohmann::ordered_json::parse(report.config_json)},
      {"seeds",
       {{"collection", value_or_null(seeds.collection >= 0, seeds.collection)},
        {"validation", seeds.validated() ? nlohmann::ordered_json{{"first", seeds.validation}, {"rollouts", seeds.validation_rollouts}}
                                         : nlohmann::ordered_json()},
        {"test", {{"first", seeds.test}, {"rollouts", seeds.test_rollouts}}}}},
      {"cells", cells},
      {"claims", claims_json(report)},
      {"beside_paper", beside_paper_json},
      {"provenance", report.provenance}};
  base::write_file_atomically(dir / "summary.json", summary.dump(2) + "\n", /*force=*/true);
}

}  // namespace

std::optional<SeedSpread> seed_spread(const CellResult& c) {
  if (c.further_runs.empty() || !c.test) return std::nullopt;
  std::vector<const EvalPoint*> tests{&*c.test};
  for (const TrainingRun& r : c.further_runs) {
    if (r.test) tests.push_back(&*r.test);
  }
  SeedSpread s;
  s.runs = static_cast<int>(tests.size());
  s.min = s.max = tests.front()->success;
  for (const EvalPoint* e : tests) {
    s.mean += e->success / s.runs;
    s.min = std::min(s.min, e->success);
    s.max = std::max(s.max, e->success);
    s.successes += static_cast<int>(std::lround(e->success * e->episodes));
    s.episodes += e->episodes;
  }
  s.pooled = static_cast<double>(s.successes) / s.episodes;
  std::tie(s.pooled_low, s.pooled_high) = base::wilson_interval(s.successes, s.episodes);
  return s;
}

int chosen_epoch(const std::vector<EvalPoint>& validation) {
  const EvalPoint* chosen = nullptr;
  for (const EvalPoint& e : validation) {
    if (!chosen || e.success > chosen->success || (e.success == chosen->success && e.epoch > chosen->epoch)) chosen = &e;
  }
  return chosen ? chosen->epoch : 0;
}

const CellResult* best_cell(const TaskResult& t) {
  const CellResult* best = nullptr;
  const auto mean = [](const EvalPoint& e) { return has_duration(e) ? e.duration_mean : INFINITY; };
  for (const CellResult& c : t.cells) {
    if (!c.chosen) continue;
    const EvalPoint &e = *c.chosen;
    if (!best || e.success > best->chosen->success ||
        (e.success == best->chosen->success && mean(e) < mean(*best->chosen))) {
      best = &c;
    }
  }
  return best;
}

double paper_success(const std::string& task, const std::string& space) {
  struct Row {
    const char *task, *space;
    double success;
  };
  static constexpr Row kTableOne[] = {
      {"pick_place", "C", 0.00},  {"pick_place", "E_E", 0.84}, {"pick_place", "E_Q", 0.46},
      {"pick_place", "E_AA", 0.13}, {"pick_place", "L_E", 0.92}, {"pick_place", "L_Q", 0.56},
      {"pick_place", "L_AA", 0.21}, {"microwave", "C", 0.30},   {"microwave", "E_E", 0.81},
      {"microwave", "E_Q", 0.34},  {"microwave", "E_AA", 0.09}, {"microwave", "L_E", 1.00},
      {"microwave", "L_Q", 0.91},  {"microwave", "L_AA", 0.41},
  };
  for (const Row& r : kTableOne) {
    if (task == r.task && space == r.space) return r.success;
  }
  return NAN;
}

std::string table_one_text(const StudyReport& report) {
  std::ostringstream s;
  const bool held = any_held(report), in_view = any_in_view(report), cameras = any_fixed_camera(report);
  const bool validated = report.seeds.validated();
  s << std::left << std::setw(22) << "Task (epochs)" << std::setw(7) << "Space" << (cameras ? "Camera           " : "")
    << (validated ? "Chosen (val)  " : "") << std::right << std::setw(10)
    << "Duration" << std::setw(8) << "Std" << "  " << std::left << std::setw(20) << "Success (95% CI)"
    << std::setw(8) << "<=500" << (held ? "Held 0/T    " : "") << (in_view ? "In view " : "") << "Paper\n";
  for (const TaskResult& t : report.tasks) {
    for (const auto& [c, e] : table_one_rows(t)) {
      s << std::left << std::setw(22) << (t.task + " (" + std::to_string(t.epochs) + ")") << std::setw(7) << space_in_frame(c);
      if (cameras) s << std::setw(17) << c.camera;
      if (validated) s << std::setw(14) << chosen_text(c);
      s << std::right << std::setw(10) << (has_duration(e) ? fixed(e.duration_mean, 1) : "-") << std::setw(8)
        << (has_duration(e) ? fixed(e.duration_std, 1) : "-") << "  " << std::left << std::setw(20) << success_text(e)
        << std::setw(8) << fixed(e.success_paper_limit, 2);
      if (held) s << std::setw(12) << held_text(c);
      if (in_view) s << std::setw(8) << in_view_text(e);
      s << fixed(paper_success(t.task, c.space), 2) << "\n";
    }
  }
  return s.str();
}

fs::path write_report(const fs::path& dir, const StudyReport& report) {
  std::ostringstream md;
  md << "# " << report.title << "\n\n";
  if (!report.status.empty()) md << "**" << report.status << "**\n\n";
  md << report.setup << "\n\n";
  const StudySeeds& seeds = report.seeds;
  const bool validated = seeds.validated();
  md << "## Seeds\n\n" << seeds_text(seeds) << "\n\n";
  md << "## Table I: success and duration " << (validated ? "at each cell's chosen checkpoint" : "at the last epoch")
     << ", on the test seeds\n\n"
     << "Duration is in control steps (50 Hz) over the successful rollouts; the interval is Wilson's 95 % "
        "interval. Best per column in bold. The last column is the paper's success rate for the same task and "
        "space (its Table I: 200 epochs for pick-and-place, 10 for the microwave, image observations).\n\n"
     << (validated ? "\"Chosen epoch\" is the checkpoint of the highest validation success (ties to the later one), "
                     "with that success in brackets; the other columns are its test rollouts. "
                   : "")
     << "\"Within 500 steps\" counts the successes inside the paper's episode limit (ours run to the task's limit), "
        "for a like-for-like comparison with its columns.";
  const bool held = any_held(report), in_view = any_in_view(report), cameras = any_fixed_camera(report);
  const bool runs = any_further_runs(report);
  if (runs) {
    md << " \"Over training seeds\" is, for the cells trained with several policy seeds (each run with its own "
          "chosen checkpoint), the mean test success over the runs with its range (lowest–highest) and their number, "
          "then the success pooled over all their test rollouts with Wilson's interval. The pooled interval counts "
          "the rollouts, not the runs, so it leaves out how much runs differ; the range shows that.";
  }
  if (cameras) {
    md << " \"Camera\" is where the policy's images come from: `ego` rides on the viewpoint arm, which the policy "
          "moves; the others are fixed-camera baselines (`wrist` on the gripper's hand, `static:*` mounted in the "
          "room), trained in the manipulation-only spaces with the viewpoint arm parked.";
  }
  if (in_view) {
    md << " \"Target in view\" is the share of the policy's frames in which its camera saw at least 20 % of the "
          "task's target (the cube, the handle), averaged over the rollouts (lookat visibility measures the same on "
          "a dataset).";
  }
  if (held) {
    md << " \"Viewpoint held\" is the success of the same checkpoint with the viewpoint arm held still: from the "
          "start (it never leaves its parked pose), then after T seconds, when the demonstrator's camera has first "
          "come to rest (the median over the demonstrations; T per task below). A policy that does not use its "
          "camera keeps its success when the camera is held.";
  }
  md << "\n\n| Task (epochs) | Space |" << (cameras ? " Camera |" : "") << (validated ? " Chosen epoch (validation) |" : "")
     << " Mean duration | Std duration | Success rate (95 % CI) | Within 500 steps |"
     << (held ? " Viewpoint held: from start / after T |" : "") << (in_view ? " Target in view |" : "")
     << (runs ? " Over training seeds |" : "") << " Paper |\n"
     << "|---|---|---|---|---|---|" << (cameras ? "---|" : "") << (validated ? "---|" : "") << (held ? "---|" : "") << (in_view ? "---|" : "")
     << (runs ? "---|" : "") << "---|\n";
  for (const TaskResult& t : report.tasks) {
    const Best b = best_of(t);
    for (const auto& [c, e] : table_one_rows(t)) {
      md << "| " << t.task << " (" << t.epochs << ") | " << space_in_frame(c) << " | " << (cameras ? c.camera + " | " : "")
         << (validated ? chosen_text(c) + " | " : "")
         << (has_duration(e) ? bold_if(e.duration_mean == b.mean, fixed(e.duration_mean, 1)) : "-") << " | "
         << (has_duration(e) ? bold_if(e.duration_std == b.std, fixed(e.duration_std, 1)) : "-") << " | "
         << bold_if(e.success == b.success, success_text(e)) << " | " << fixed(e.success_paper_limit, 2) << " | "
         << (held ? held_text(c) + " | " : "") << (in_view ? in_view_text(e) + " | " : "")
         << (runs ? spread_text(c) + " | " : "") << fixed(paper_success(t.task, c.space), 2) << " |\n";
    }
  }
  md << "\n";
  if (held) {
    for (const TaskResult& t : report.tasks) {
      if (std::isfinite(t.first_view_s)) md << "- " << t.task << ": T = " << fixed(t.first_view_s, 1) << " s.\n";
    }
    md << "\n";
  }
  bool any_policy = false;
  for (const TaskResult& t : report.tasks) {
    const CellResult* best = best_cell(t);
    if (best && !best->policy.empty()) {
      if (!any_policy) {
        md << "Exported policies (the best " << (cameras ? "cell" : "space") << " of each task on the "
           << (validated ? "validation seeds" : "test seeds, as this study has no validation seeds")
           << "; ties go to the shorter mean duration):\n\n";
      }
      any_policy = true;
      md << "- " << t.task << " " << cell_label(*best, cameras) << ": `" << best->policy << "` (`lookat eval " << best->policy
         << " --out DIR`)";
      if (const auto& own = best->policy_eval) {
        md << "; retrained, as its run's checkpoints were gone, without reproducing that run, so evaluated on its own: "
           << success_text(*own) << " over " << own->episodes << " rollouts";
      }
      md << "\n";
    }
  }
  if (any_policy) md << "\n";
  for (const TaskResult& t : report.tasks) {
    const BesidePaper b = beside_paper(t);
    if (b.ours.empty()) continue;
    md << "- " << t.task << ": best space here " << best_names(b.spaces, b.ours) << ", in the paper "
       << best_names(b.spaces, b.paper) << "; Spearman's ρ of this study's success with the paper's over the spaces: "
       << (std::isfinite(b.rho.rho) ? signed_interval(b.rho.rho, b.rho.low, b.rho.high) : std::string("n/a"))
       << " (n = " << b.ours.size() << ", Fisher z).\n";
  }
  md << "\n";
  write_claims(md, report);
  write_ablations(md, report);
  if (cameras) {
    md << "\n## Moving camera against fixed cameras\n\n"
          "Each task's cells, best first: the viewpoint arm's camera, which the policy moves (`ego`), against the "
          "fixed-camera baselines, whose policies move the gripper arm alone. \"Target in view\" is how often the "
          "policy's camera saw the target during its rollouts.\n\n";
    for (const TaskResult& t : report.tasks) write_camera_comparison(md, t);
  }
  md << "\n## Success versus training epochs (Fig. 3)\n\n"
     << (validated ? "On the validation seeds: these evaluations choose the checkpoints.\n\n"
                   : "On the test seeds.\n\n");
  for (const TaskResult& t : report.tasks) {
    const std::string curve = validated ? "validation success rate" : "success rate";
    LinePlot plot{t.task + ": " + curve + " versus training epochs", "epoch", curve, {}, 0, 1};
    std::vector<int> epochs;
    for (const CellResult& c : t.cells) {
      Series s{cell_label(c, cameras), {}, {}};
      for (const EvalPoint& e : c.evals) {
        s.x.push_back(e.epoch);
        s.y.push_back(e.success);
        if (std::find(epochs.begin(), epochs.end(), e.epoch) == epochs.end()) epochs.push_back(e.epoch);
      }
      if (!s.x.empty()) plot.series.push_back(s);
    }
    std::sort(epochs.begin(), epochs.end());
    md << "### " << t.task << "\n\n";
    if (epochs.empty()) {
      md << "No evaluation yet.\n\n";
      continue;
    }
    md << "| Space |";
    for (int e : epochs) md << " epoch " << e << " |";
    md << "\n|---|";
    for (size_t k = 0; k < epochs.size(); ++k) md << "---|";
    md << "\n";
    for (const CellResult& c : t.cells) {
      md << "| " << cell_label(c, cameras) << " |";
      for (int epoch : epochs) {
        const auto it = std::find_if(c.evals.begin(), c.evals.end(), [&](const EvalPoint& e) { return e.epoch == epoch; });
        md << " " << (it == c.evals.end() ? "-" : fixed(it->success, 2)) << " |";
      }
      md << "\n";
    }
    if (!plot.series.empty()) {
      const std::string png = "success_" + t.task + ".png";
      write_line_plot_png(dir / png, plot, /*force=*/true);
      md << "\n![success versus epochs, " << t.task << "](" << png << ")\n";
    }
    md << "\n";
  }
  md << "## Frequency analysis (Fig. 4)\n\n"
     << "X_k = (1/M) Σ_m log(1 + |FFT(x_m)|_k) over the normalised state and action columns of all demonstrations; "
        "HFC is the mean of X_k over the upper half of the bins. Spearman's ρ is over the spaces of a task "
        "(n/a when the success rates are all equal)"
     << (cameras ? "; where a task's cells differ in camera, a space's success is its cell's through the camera of the "
                   "task's first cell (\"-\" where it has none), so that ρ compares spaces, not cameras"
                 : "")
     << ".\n\n";
  for (const TaskResult& t : report.tasks) {
    md << "### " << t.task << "\n\n";
    if (!t.heatmap.empty()) md << "![frequency heatmap, " << t.task << "](" << t.heatmap << ")\n\n";
    md << "| Space | Dimension | HFC | Success |\n|---|---|---|---|\n";
    std::vector<double> success, hfc, dim;
    // One row a space (its spectrum is the same whatever the camera), with the
    // success of its cell through the task's first cell's camera, so that ρ
    // compares spaces, not cameras.
    const std::string spectra_camera = t.cells.empty() ? std::string(robot::mjcf::kEgoCamera) : t.cells.front().camera;
    std::set<std::string> listed;
    for (const CellResult& c : t.cells) {
      if (!listed.insert(space_in_frame(c)).second) continue;
      const auto same_camera = std::find_if(t.cells.begin(), t.cells.end(), [&](const CellResult& o) {
        return o.space == c.space && o.rotation_frame == c.rotation_frame && o.camera == spectra_camera;
      });
      const EvalPoint* last = same_camera == t.cells.end() ? nullptr : final_eval(t, *same_camera);
      md << "| " << space_in_frame(c) << " | " << c.dim << " | " << fixed(c.hfc, 4) << " | "
         << (last ? fixed(last->success, 2) : "-") << " |\n";
      if (last) {
        success.push_back(last->success);
        hfc.push_back(c.hfc);
        dim.push_back(c.dim);
      }
    }
    // With its interval: over a handful of spaces a bare ρ reads as a trend.
    const auto rho_text = [&](const std::vector<double>& x) {
      const base::RankCorrelation r = base::spearman_with_interval(success, x);
      return std::isfinite(r.rho) ? signed_interval(r.rho, r.low, r.high) : std::string("n/a");
    };
    md << "\nSpearman's ρ of success with HFC: " << rho_text(hfc) << "; with dimension: " << rho_text(dim)
       << " (n = " << success.size() << ", Fisher z).\n\n";
  }
  bool any_video = false;
  for (const TaskResult& t : report.tasks) {
    for (const CellResult& c : t.cells) any_video = any_video || !c.video.empty();
  }
  if (any_video) {
    md << "## Videos\n\nOne rollout of each final policy (its camera's view beside the overview):\n\n";
    for (const TaskResult& t : report.tasks) {
      for (const CellResult& c : t.cells) {
        if (!c.video.empty()) md << "- " << t.task << " " << cell_label(c, cameras) << ": [" << c.video << "](" << c.video << ")\n";
      }
    }
    md << "\n";
  }
  md << "## Wall time per stage\n\n| Stage | Wall time (s) |\n|---|---|\n";
  double total = 0;
  for (const auto& [stage, seconds] : report.timings) {
    md << "| " << stage << " | " << fixed(seconds, 1) << " |\n";
    total += seconds;
  }
  md << "| sum over the stages (cells in parallel overlap) | " << fixed(total, 1) << " |\n\n";
  if (!report.provenance.empty()) md << "## Binary\n\n" << report.provenance << "\n\n";
  md << "## Configuration\n\nReproduce with `" << report.rerun << "`.\n\n```yaml\n" << report.config_yaml << "```\n";
  const fs::path path = dir / "REPORT.md";
  base::write_file_atomically(path, md.str(), /*force=*/true);
  write_summary_json(dir, report);
  write_report_page(dir, report);
  return path;
}

}  // namespace lookat::analysis
