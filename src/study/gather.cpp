// The study's report from what is on disk: each cell's evaluations, held
// viewpoints, video and exported policy, each task's spectra and T, the
// timings and the configuration; written after every evaluation.
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "base/text.h"
#include "analysis/frequency.h"
#include "base/json_file.h"
#include "spaces/spaces.h"
#include "study/binary.h"
#include "study/run_outputs.h"
#include "study/runner.h"

namespace lookat::study {
namespace fs = std::filesystem;

analysis::StudyReport StudyRunner::gather() const {
  analysis::StudyReport r;
  const std::string overrides = base::join(c_.overrides, " ");
  r.title = "lookat study: " +
            (c_.cells.empty() ? std::to_string(c_.tasks.size()) + " task(s) x " + std::to_string(c_.spaces.size()) + " space(s)"
                              : std::to_string(c_.cells.size()) + " cells") +
            ", observation: " + policy::describe(policy_.obs);
  std::string epoch_size = "an epoch is one pass over the training windows";
  if (policy_.steps_per_epoch > 0) {
    epoch_size = "an epoch is " + std::to_string(policy_.steps_per_epoch) + " gradient steps of batch " +
                 std::to_string(policy_.batch_size);
  }
  std::vector<std::string> demos, own;
  for (const auto& task : c_.tasks) {
    if (layout_.given_dataset(task)) {
      own.push_back(task + " from `" + c_.datasets.at(task) + "`");
    } else {
      demos.push_back(std::to_string(c_.demos_for(task)) + " (" + task + ")");
    }
  }
  r.setup = (demos.empty() ? "" : "Expert demonstrations: " + base::join(demos, ", ") + ", seeds from " +
                                      std::to_string(c_.collect_seed) + "; ") +
            (own.empty() ? "" : "demonstrations of one's own: " + base::join(own, ", ") + "; ") + "policy preset `" +
            c_.preset + "`" + (overrides.empty() ? "" : " with `" + overrides + "`") + "; observation: " +
            policy::describe(policy_.obs) + "; " + epoch_size + "; an evaluation every " +
            std::to_string(c_.eval_every) + " epochs and at the last (the seeds below).";
  int evals_done = 0, evals_total = 0;
  for (const auto& task : c_.tasks) {
    if (layout_.cells_of(task).empty()) continue;
    analysis::TaskResult t;
    t.task = task;
    t.epochs = c_.epochs_for(task);
    t.demos = c_.demos_for(task);
    std::map<std::pair<std::string, std::string>, double> hfc;  // (frame, space) -> HFC
    for (const std::string& frame : layout_.frames_of(task)) {
      const fs::path hfc_file = analysis::frequency_files(layout_.freq_dir(task, frame)).json;
      if (!fs::exists(hfc_file)) continue;
      const nlohmann::json parsed = base::read_json_file(hfc_file, "delete its folder and rerun the study");  // outlives the loop
      for (const auto& s : parsed.at("spaces")) hfc[{frame, s.at("space").get<std::string>()}] = s.at("hfc").get<double>();
      if (frame == layout_.frames_of(task).front()) {
        t.heatmap = fs::relative(analysis::frequency_files(layout_.freq_dir(task, frame)).heatmap, o_.out).string();
      }
    }
    // One training run's curve, chosen point and test point, as far as they are done.
    const auto read_run = [&](const Cell& c, std::vector<analysis::EvalPoint>& curve,
                              std::optional<analysis::EvalPoint>& at_chosen, std::optional<analysis::EvalPoint>& test) {
      for (int epoch : c_.eval_epochs(task)) {
        const fs::path file = layout_.summary(c, epoch, {}, curve_seeds());
        ++evals_total;
        if (!fs::exists(file)) continue;
        ++evals_done;
        curve.push_back(eval_point(file));
      }
      evals_total += evaluations_after_curve(c);
      const int chosen = chosen_on(task, curve);  // the curve just read is the one that chooses
      if (chosen == 0) return 0;
      for (const analysis::EvalPoint& e : curve) {
        if (e.epoch == chosen) at_chosen = e;
      }
      if (fs::exists(layout_.summary(c, chosen))) {
        test = eval_point(layout_.summary(c, chosen));
        if (c_.validated()) ++evals_done;
      }
      return chosen;
    };
    for (const Cell& c : layout_.cells_of(task)) {
      analysis::CellResult cell;
      cell.space = c.space;
      cell.camera = c.camera;
      cell.rotation_frame = c.rotation_frame;
      cell.dim = spaces::by_name(c.space).dim;
      cell.run = fs::relative(layout_.run_dir(c), o_.out).string();
      cell.hfc = hfc.count({c.rotation_frame, c.space}) ? hfc[{c.rotation_frame, c.space}] : NAN;
      const int chosen = read_run(c, cell.evals, cell.chosen, cell.test);
      if (cell.test) {
        cell.videos = rollout_videos(layout_.summary(c, chosen), o_.out);
        if (!cell.videos.empty()) cell.video = cell.videos.front().path;
      }
      // Its further training runs: those scheduled, and a best cell's, begun once the best was known.
      for (const Cell& run : c_.further_runs(c)) {
        const auto& scheduled = layout_.cells();
        if (std::find(scheduled.begin(), scheduled.end(), run) == scheduled.end() && !fs::exists(layout_.run_dir(run))) continue;
        analysis::TrainingRun further;
        further.training_seed = run.training_seed;
        std::vector<analysis::EvalPoint> curve;
        read_run(run, curve, further.chosen, further.test);
        cell.further_runs.push_back(further);
      }
      if (chosen > 0) {
        for (const eval::Ablation& a : ablations(c)) {
          const fs::path file = layout_.summary(c, chosen, a);
          if (!fs::exists(file)) continue;
          ++evals_done;
          if (a.viewpoint.mode == eval::ViewpointMode::hold) {
            cell.held.push_back({a.viewpoint.hold_after_s, eval_point(file)});
          } else {
            cell.ablated.push_back({study_ablation_name(a), eval_point(file)});
          }
        }
      }
      if (fs::exists(layout_.policy_dir(c) / "policy.json") && cell.test) {
        cell.policy = shown_path(layout_.policy_dir(c), o_.out);
        // Exported from a retrain that is another run: its own evaluation.
        const fs::path own_eval = StudyLayout::summary_in(layout_.retrain_dir(c), cell.test->epoch);
        if (fs::exists(own_eval)) cell.policy_eval = eval_point(own_eval);
      }
      t.cells.push_back(cell);
    }
    {
      const std::lock_guard lock(data_mutex_);
      if (ablation() && first_view_s_.count(task)) t.first_view_s = first_view_s_.at(task);
    }
    if (!std::isfinite(t.first_view_s)) {  // a clone without the data: T as the held evaluations used it
      for (const analysis::CellResult& c : t.cells) {
        for (const analysis::HeldViewpoint& h : c.held) {
          if (h.hold_after_s > 0) t.first_view_s = h.hold_after_s;
        }
      }
    }
    r.tasks.push_back(t);
  }
  r.seeds.collection = c_.datasets.size() == c_.tasks.size() ? -1 : c_.collect_seed;
  r.seeds.validation = c_.validation_seed;
  r.seeds.validation_rollouts = c_.validation_rollouts;
  r.seeds.test = c_.eval_seed;
  r.seeds.test_rollouts = c_.rollouts;
  r.timings = progress_.timings();
  r.config_yaml = read_text(o_.out / "study.yaml");
  r.config_json = to_json(c_);
  r.obs = policy::to_string(policy_.obs);
  r.rerun = "lookat study --config " + (o_.out / "study.yaml").string() + " --out " + o_.out.string();
  r.provenance = provenance_summary(o_.out);
  if (evals_done < evals_total) {
    r.status = "Partial report: " + std::to_string(evals_done) + " of " + std::to_string(evals_total) +
               " evaluations done; Table I lists the cells whose chosen checkpoint has its test evaluation. The study is running, "
               "or `" + r.rerun + "` continues it.";
  }
  return r;
}

analysis::StudyReport StudyRunner::write_report() {
  const std::lock_guard lock(report_mutex_);  // cells finish in parallel; one writer at a time
  // One cell of a cluster's study leaves the report to the report job:
  // runners on several hosts would overwrite each other's plots.
  if (o_.part == StudyPart::cell) return {};
  analysis::StudyReport report = gather();
  analysis::write_report(o_.out, report);
  return report;
}

}  // namespace lookat::study
