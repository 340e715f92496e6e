// `lookat study` (the comparative study from a config) and `lookat demo` (a
// small study on the embedded default, the first thing a new user runs).
#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "cli/interrupt.h"
#include "cli/progress.h"
#include "eval/evaluate.h"
#include "policy/policy.h"
#include "study/slurm.h"
#include "study/study.h"

namespace lookat::cli {
namespace {

struct StudyArgs {
  std::string config, out;
  std::vector<std::string> overrides;
  int workers = 0;  // 0: the config's
  bool force = false;
  bool allow_binary_change = false;
  int cell = -1;    // --cell
  int threads = 0;  // --threads; 0: SLURM_CPUS_PER_TASK, else every core
  bool report = false, report_only = false, slurm = false;
  study::SlurmOptions slurm_options;
};

study::StudyOptions study_options(const StudyArgs& a) {
  study::StudyOptions o;
  o.model = &robot::default_model();
  o.config = study::load_study_config(a.config);
  for (const auto& s : a.overrides) study::apply_study_override(o.config, s);
  if (a.workers < 0) throw std::invalid_argument("--workers must be at least 1");
  if (a.workers > 0) o.config.workers = a.workers;
  o.out = a.out;
  o.force = a.force;
  o.allow_binary_change = a.allow_binary_change;
  if ((a.cell >= 0) + a.report + a.report_only + a.slurm > 1) {
    throw std::invalid_argument("choose one of --cell, --report, --report-only and --slurm");
  }
  const study::SlurmOptions& so = a.slurm_options;
  if (!a.slurm && (!so.partition.empty() || !so.time_limit.empty() || so.max_parallel != 0 || so.gpus_per_cell != 0 ||
                   so.cpus_per_cell != study::SlurmOptions{}.cpus_per_cell || so.dry_run)) {
    throw std::invalid_argument("--partition, --time, --max-parallel, --gpus-per-cell, --cpus-per-cell and --dry-run "
                                "go with --slurm");
  }
  if (a.threads > 0 && a.cell < 0) {
    throw std::invalid_argument("--threads goes with --cell (a whole study shares the cores out among its workers; "
                                "set workers= instead)");
  }
  if (a.cell >= 0) {
    o.part = study::StudyPart::cell;
    o.cell = a.cell;
    // 0 outside Slurm: all of the machine's
    o.threads = a.threads > 0 ? a.threads : study::slurm_cpus_per_task();
  }
  if (a.report) o.part = study::StudyPart::report;
  if (a.report_only) o.part = study::StudyPart::report_only;
  return o;
}

int submit(const StudyArgs& a) {
  const study::SlurmSubmission s = study::submit_to_slurm(study_options(a), a.slurm_options);
  std::cout << "wrote " << s.cells_script.string() << " (" << s.cells << " array tasks, one per cell) and "
            << s.report_script.string() << "\n";
  if (a.slurm_options.dry_run) {
    std::cout << "not submitted (--dry-run); submit with:\n  jobid=$(sbatch --parsable " << s.cells_script.string()
              << ")\n  sbatch --dependency=afterok:$jobid " << s.report_script.string() << "\n";
  } else {
    std::cout << "submitted: cells job " << s.cells_job << ", report job " << s.report_job
              << " (after every cell succeeds)\n  squeue -j " << s.cells_job << "," << s.report_job
              << "      logs: " << (s.cells_script.parent_path() / "logs").string()
              << "\n  the report by hand, any time: bash " << s.report_script.string() << "\n";
  }
  return 0;
}

int run(const StudyArgs& a, const std::string& what) {
  if (a.slurm) return submit(a);
  const study::StudyOptions o = study_options(a);
  install_interrupt_handler();
  std::unique_ptr<Progress> bar;
  int last_done = 0;
  constexpr long kScale = 1000;  // progress in 0.1 % of the weighed work
  const study::StudyResult r = study::run_study(
      o,
      [&](const study::StudyEvent& e) {
        if (e.stages_done == e.stages_reused && e.stages_done > last_done) {  // reused: counted, not drawn
          last_done = e.stages_done;
          return;
        }
        const auto scaled = [&](double w) { return e.work_total > 0 ? std::lround(kScale * w / e.work_total) : 0L; };
        if (!bar) {
          if (e.stages_reused > 0) std::cerr << what << ": " << e.stages_reused << " stages finished before, reused\n";
          bar = std::make_unique<Progress>(what, kScale, scaled(e.work_reused), /*percent=*/true);
        }
        bar->set_already(scaled(e.work_reused));
        if (e.stages_done != last_done) {
          bar->finish(scaled(e.work_done), e.stage);  // one line per finished stage
        } else {
          bar->update(scaled(e.work_done), e.stage);
        }
        last_done = e.stages_done;
      },
      interrupt_requested);
  std::cerr << "\n";
  for (const std::string& w : r.warnings) std::cerr << "warning: " << w << "\n";
  if (r.interrupted) {
    std::cerr << "stopped; every finished stage is kept in " << o.out.string()
              << "; run the same command again to continue\n";
    // Slurm's warning or a preemption: this array task goes back in the queue.
    const int signal = interrupt_signal();
    if (o.part == study::StudyPart::cell && (signal == SIGUSR1 || signal == SIGTERM)) {
      // A preemption may already have requeued it: then scontrol refuses, and
      // that is not this stop's failure.
      try {
        const std::string requeued = study::requeue_this_array_task();
        if (!requeued.empty()) std::cerr << requeued << "\n";
      } catch (const std::exception& e) {
        std::cerr << "could not requeue this array task (" << e.what() << "); if it is not pending again, "
                  << "resubmit it with scontrol requeue <array>_<task>\n";
      }
    }
    return 130;
  }
  if (o.part == study::StudyPart::cell) {
    std::cout << "cell " << o.cell << " done; the report job (or lookat study ... --report) writes REPORT.md\n";
    return 0;
  }
  std::cout << "\n" << r.table << "\nReport: " << r.report.string() << " (" << r.stages_run << " stages run, "
            << r.stages_reused << " reused)\n";
  return 0;
}

struct ShippedArgs {
  // From the repository's root, where the README runs the demo: each study's
  // exported best policies.
  // (a test holds each to a folder of the repository).
  std::vector<std::string> policies = {"results/cpu/policies", "results/pick_place-282/policies"};
  int rollouts = 5;
  bool only = false;
};

// The image policies the repository ships (results/<study>/policies/<cell>),
// a few rollouts each with one video: the demo's own short training cannot
// teach a policy to see through the camera's image, these can. A folder that
// is not there is passed over (a study not yet shipped). A rerun reads the
// finished evaluations back.
int evaluate_shipped(const ShippedArgs& a, const std::filesystem::path& out) {
  namespace fs = std::filesystem;
  std::vector<fs::path> dirs;
  std::string searched;
  for (const std::string& folder : a.policies) {
    searched += (searched.empty() ? "" : ", ") + folder;
    if (!fs::is_directory(folder)) continue;
    std::vector<fs::path> found;
    for (const auto& entry : fs::directory_iterator(folder)) {
      if (policy::is_exported_policy(entry.path())) found.push_back(entry.path());
    }
    std::sort(found.begin(), found.end());
    dirs.insert(dirs.end(), found.begin(), found.end());
  }
  if (dirs.empty()) {
    std::cout << "\nNo shipped image policies in " << searched
              << " (run lookat demo from the repository's root, or pass --policies DIR)\n";
    return 0;
  }
  std::cout << "\nThe shipped image policies, " << a.rollouts << " rollouts each:\n";
  for (const fs::path& dir : dirs) {
    eval::EvalOptions o;
    o.model = &robot::default_model();
    o.run_dir = dir;
    // Named by study and cell: two studies ship cells of one name (results/<study>/policies/<cell>).
    const std::string study = dir.parent_path().parent_path().filename().string();
    const std::string name = (study.empty() ? "" : study + "_") + dir.filename().string();
    o.out = out / "shipped" / name;
    o.episodes = a.rollouts;
    o.videos = 1;
    o.resume = true;
    if (!fs::exists(o.out / "summary.json")) {
      Progress bar(name, o.episodes);
      bool interrupted = false;
      const auto on_rollout = [&](const eval::EvalProgress& p) {
        bar.set_already(p.resumed);
        bar.update(p.done);
      };
      eval::evaluate(o, on_rollout, interrupt_requested, &interrupted);
      if (interrupted) {
        std::cerr << "\nstopped; finished rollouts are kept in " << o.out.string() << "; rerun to continue\n";
        return 130;
      }
      bar.finish(o.episodes);
    }
    const nlohmann::json summary = nlohmann::json::parse(std::ifstream(o.out / "summary.json"));
    std::cout << "  " << std::left << std::setw(36) << name << " success " << std::fixed
              << std::setprecision(2) << summary.at("success_rate").get<double>() << " ("
              << summary.at("episodes").get<int>() << " rollouts), video in " << (o.out / "videos").string() << "\n";
  }
  return 0;
}

void add_common(CLI::App* cmd, StudyArgs& a) {
  cmd->add_option("--workers", a.workers, "cells (task x space) trained and evaluated at once (default: the config's)");
  cmd->add_flag("--force", a.force, "start again over a study made with another configuration");
  cmd->add_flag("--allow-binary-change", a.allow_binary_change,
                "resume with another lookat binary, or on a CPU with other features, than the study's frozen one "
                "(bin/lookat); the report marks the stages made so");
  cmd->add_option("overrides", a.overrides, "study settings as key=value, e.g. rollouts=20 spaces=[L_E,C]");
}

}  // namespace

void add_study_commands(CLI::App& app, Action& action) {
  std::string names;
  for (const auto& n : study::study_config_names()) names += (names.empty() ? "" : ", ") + n;
  auto* cmd = app.add_subcommand(
      "study",
      "The comparative study (paper Table I, Figs. 3 and 4) as one resumable job: for each task collect the\n"
      "demonstrations and analyse their spectra, train a policy in each space, evaluate it every eval_every\n"
      "epochs, and write REPORT.md with plots. A finished stage is never recomputed: run the same command\n"
      "again after a stop to continue.");
  auto a = std::make_shared<StudyArgs>();
  a->config = "cpu";
  cmd->add_option("--config", a->config, "embedded config (" + names + ") or a .yaml file")->capture_default_str();
  cmd->add_option("--out", a->out, "study folder (default: study-<config>)");
  add_common(cmd, *a);
  cmd->add_option("--cell", a->cell, "run only cell I of the config's cells (0-based), as a cluster's array task does")
      ->check(CLI::Range(0, 100000));
  cmd->add_option("--threads", a->threads,
                  "with --cell: the cell's libtorch threads (default: SLURM_CPUS_PER_TASK, else every core); the "
                  "threads a whole study gives a cell (cores / workers) repeat its runs to the bit")
      ->check(CLI::Range(1, 4096));
  cmd->add_flag("--report", a->report, "only write REPORT.md of what is finished (and export finished tasks' best policies)");
  cmd->add_flag("--report-only", a->report_only,
                "only write REPORT.md, summary.json and the web page report/index.html of what is finished; "
                "nothing is trained, evaluated or exported (a study's clone, or a running study)");
  cmd->add_flag("--slurm", a->slurm, "write slurm/ in the study folder and submit it: one array task per cell, then the report");
  auto& so = a->slurm_options;
  cmd->add_option("--partition", so.partition, "with --slurm: the partition");
  cmd->add_option("--time", so.time_limit, "with --slurm: each array task's time limit (HH:MM:SS or D-HH:MM:SS)");
  cmd->add_option("--max-parallel", so.max_parallel, "with --slurm: array tasks at once (0: no limit)")->capture_default_str();
  cmd->add_option("--gpus-per-cell", so.gpus_per_cell, "with --slurm: GPUs per array task")->capture_default_str();
  cmd->add_option("--cpus-per-cell", so.cpus_per_cell, "with --slurm: CPU cores per array task")->capture_default_str();
  cmd->add_flag("--dry-run", so.dry_run, "with --slurm: write the scripts, submit nothing");
  cmd->callback([&action, a] {
    action = [a] {
      StudyArgs args = *a;
      if (args.out.empty()) args.out = "study-" + std::filesystem::path(args.config).stem().string();
      return run(args, "study");
    };
  });

  auto* demo = app.add_subcommand(
      "demo",
      "The main job on an embedded default: a small study of both tasks in the L_E, E_E and C spaces, the\n"
      "policy seeing the task keypoints its moving camera shows (obs=visible): a few dozen demonstrations,\n"
      "short training, 20 rollouts each, with the viewpoint held and not, and the frequency analysis. It aims\n"
      "at 15 minutes on 2 cores (docs/benchmarks.md logs its time on each CPU it ran on). Prints Table I and\n"
      "writes REPORT.md, plots and videos.");
  auto d = std::make_shared<StudyArgs>();
  d->config = "demo";
  d->out = "lookat-demo";
  auto shipped = std::make_shared<ShippedArgs>();
  demo->add_option("--out", d->out, "output folder")->capture_default_str();
  demo->add_option("--policies", shipped->policies,
                   "folders of shipped image policies it also evaluates (repeat it, or separate them by commas)")
      ->capture_default_str()
      ->delimiter(',')
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  demo->add_option("--shipped-rollouts", shipped->rollouts, "rollouts per shipped policy (0: none)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000));
  demo->add_flag("--shipped-only", shipped->only, "only evaluate the shipped policies (about a minute)");
  add_common(demo, *d);
  demo->callback([&action, d, shipped] {
    action = [d, shipped] {
      const int code = shipped->only ? 0 : run(*d, "demo");
      if (code != 0) return code;
      if (shipped->rollouts > 0) {
        install_interrupt_handler();
        if (const int c = evaluate_shipped(*shipped, d->out); c != 0) return c;
      }
      if (!shipped->only) {
        std::cout << "\nOpen " << d->out << "/REPORT.md for the table, the plots and the videos. The full study:\n"
                  << "  lookat study --config cpu     (all seven spaces, sized for a 2-core CPU)\n"
                  << "  lookat study --config paper   (the paper's sizes, for a GPU workstation)\n";
      }
      return 0;
    };
  });
}

}  // namespace lookat::cli
