#include "analysis/report.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <numeric>
#include <sstream>

#include "analysis/plot.h"
#include "data/atomic_file.h"

namespace lookat::analysis {
namespace fs = std::filesystem;
namespace {

std::vector<double> ranks(const std::vector<double>& v) {
  std::vector<size_t> order(v.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return v[a] < v[b]; });
  std::vector<double> r(v.size());
  for (size_t i = 0; i < order.size();) {
    size_t j = i;
    while (j + 1 < order.size() && v[order[j + 1]] == v[order[i]]) ++j;
    for (size_t k = i; k <= j; ++k) r[order[k]] = 0.5 * (i + j) + 1;  // ties share their mean rank
    i = j + 1;
  }
  return r;
}

std::string fixed(double x, int digits) {
  if (!std::isfinite(x)) return "n/a";
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << x;
  return s.str();
}

std::string success_text(const EvalPoint& e) {
  return fixed(e.success, 2) + " [" + fixed(e.ci_low, 2) + ", " + fixed(e.ci_high, 2) + "]";
}

bool has_duration(const EvalPoint& e) { return e.success > 0; }

/// The evaluation at the task's last epoch, the one Table I reports; null
/// while the cell has not reached it (a study still running).
const EvalPoint* final_eval(const TaskResult& t, const CellResult& c) {
  return !c.evals.empty() && c.evals.back().epoch == t.epochs ? &c.evals.back() : nullptr;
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

}  // namespace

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

std::string table_one_text(const StudyReport& report) {
  std::ostringstream s;
  s << std::left << std::setw(22) << "Task (epochs)" << std::setw(7) << "Space" << std::right << std::setw(10)
    << "Duration" << std::setw(8) << "Std" << "  " << std::left << std::setw(20) << "Success (95% CI)"
    << "Paper\n";
  for (const TaskResult& t : report.tasks) {
    for (const auto& [c, e] : table_one_rows(t)) {
      s << std::left << std::setw(22) << (t.task + " (" + std::to_string(t.epochs) + ")") << std::setw(7) << c.space
        << std::right << std::setw(10) << (has_duration(e) ? fixed(e.duration_mean, 1) : "-") << std::setw(8)
        << (has_duration(e) ? fixed(e.duration_std, 1) : "-") << "  " << std::left << std::setw(20) << success_text(e)
        << fixed(paper_success(t.task, c.space), 2) << "\n";
    }
  }
  return s.str();
}

fs::path write_report(const fs::path& dir, const StudyReport& report) {
  std::ostringstream md;
  md << "# " << report.title << "\n\n";
  if (!report.status.empty()) md << "**" << report.status << "**\n\n";
  md << report.setup << "\n\n";
  md << "## Table I: success and duration at the last epoch\n\n"
     << "Duration is in control steps (50 Hz) over the successful rollouts; the interval is Wilson's 95 % "
        "interval. Best per column in bold. The last column is the paper's success rate for the same task and "
        "space (its Table I: 200 epochs for pick-and-place, 10 for the microwave, image observations).\n\n"
     << "| Task (epochs) | Space | Mean duration | Std duration | Success rate (95 % CI) | Paper |\n"
     << "|---|---|---|---|---|---|\n";
  for (const TaskResult& t : report.tasks) {
    const Best b = best_of(t);
    for (const auto& [c, e] : table_one_rows(t)) {
      md << "| " << t.task << " (" << t.epochs << ") | " << c.space << " | "
         << (has_duration(e) ? bold_if(e.duration_mean == b.mean, fixed(e.duration_mean, 1)) : "-") << " | "
         << (has_duration(e) ? bold_if(e.duration_std == b.std, fixed(e.duration_std, 1)) : "-") << " | "
         << bold_if(e.success == b.success, success_text(e)) << " | " << fixed(paper_success(t.task, c.space), 2)
         << " |\n";
    }
  }
  md << "\n";
  for (const TaskResult& t : report.tasks) {
    std::vector<std::string> spaces;
    std::vector<double> ours, paper;
    for (const auto& [c, e] : table_one_rows(t)) {
      const double p = paper_success(t.task, c.space);
      if (!std::isfinite(p)) continue;
      spaces.push_back(c.space);
      ours.push_back(e.success);
      paper.push_back(p);
    }
    if (ours.empty()) continue;
    md << "- " << t.task << ": best space here " << best_names(spaces, ours) << ", in the paper "
       << best_names(spaces, paper)
       << "; Spearman's ρ of this study's success with the paper's over the spaces: " << fixed(spearman(ours, paper), 2)
       << " (n = " << ours.size() << ").\n";
  }
  md << "\n## Success versus training epochs (Fig. 3)\n\n";
  for (const TaskResult& t : report.tasks) {
    LinePlot plot{t.task + ": success rate versus training epochs", "epoch", "success rate", {}, 0, 1};
    std::vector<int> epochs;
    for (const CellResult& c : t.cells) {
      Series s{c.space, {}, {}};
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
      md << "| " << c.space << " |";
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
        "(n/a when the success rates are all equal).\n\n";
  for (const TaskResult& t : report.tasks) {
    md << "### " << t.task << "\n\n";
    if (!t.heatmap.empty()) md << "![frequency heatmap, " << t.task << "](" << t.heatmap << ")\n\n";
    md << "| Space | Dimension | HFC | Success |\n|---|---|---|---|\n";
    std::vector<double> success, hfc, dim;
    for (const CellResult& c : t.cells) {
      const EvalPoint* last = final_eval(t, c);
      md << "| " << c.space << " | " << c.dim << " | " << fixed(c.hfc, 4) << " | "
         << (last ? fixed(last->success, 2) : "-") << " |\n";
      if (last) {
        success.push_back(last->success);
        hfc.push_back(c.hfc);
        dim.push_back(c.dim);
      }
    }
    md << "\nSpearman's ρ of success with HFC: " << fixed(spearman(success, hfc), 2)
       << "; with dimension: " << fixed(spearman(success, dim), 2) << " (n = " << success.size() << ").\n\n";
  }
  bool any_video = false;
  for (const TaskResult& t : report.tasks) {
    for (const CellResult& c : t.cells) any_video = any_video || !c.video.empty();
  }
  if (any_video) {
    md << "## Videos\n\nOne rollout of each final policy (ego view beside the overview):\n\n";
    for (const TaskResult& t : report.tasks) {
      for (const CellResult& c : t.cells) {
        if (!c.video.empty()) md << "- " << t.task << " " << c.space << ": [" << c.video << "](" << c.video << ")\n";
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
  md << "## Configuration\n\nReproduce with `" << report.rerun << "`.\n\n```yaml\n" << report.config_yaml << "```\n";
  const fs::path path = dir / "REPORT.md";
  data::write_file_atomically(path, md.str(), /*force=*/true);
  return path;
}

}  // namespace lookat::analysis
