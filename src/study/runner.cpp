// The study runner: prepares the study's folder (its configuration checked
// against the stored one, the binary frozen), schedules the stages (datasets,
// spectra, cells side by side, exports) for a whole study, one cell or the
// report, and runs the children that train, evaluate and export.
#include "study/runner.h"

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <thread>
#include <tuple>

#include "base/atomic_file.h"
#include "observation/observation.h"
#include "policy/config.h"
#include "robot/mjcf.h"
#include "spaces/spaces.h"
#include "study/binary.h"
#include "study/child_process.h"
#include "study/run_outputs.h"
#include "study/worker_pool.h"

namespace lookat::study {
namespace fs = std::filesystem;

StudyRunner::StudyRunner(const StudyOptions& o, const std::function<void(const StudyEvent&)>& on_event,
                         const std::function<bool()>& stop)
    : o_(o),
      c_(o.config),
      model_(robot::required(o.model, "lookat study")),
      stop_(stop),
      policy_(c_.policy_config()),
      layout_(o.out, c_),
      cost_(c_, policy_),
      progress_(o.out / "timings.json", layout_.lock("timings"), on_event, [this] { return totals(); }) {}

StudyRunner::PartWork StudyRunner::part_work() const {
  // An out-of-range --cell is refused by prepare(); until then it counts as the whole study.
  if (o_.part == StudyPart::cell && o_.cell >= 0 && static_cast<size_t>(o_.cell) < layout_.cells().size()) {
    const Cell& c = layout_.cells()[static_cast<size_t>(o_.cell)];
    return {{c}, layout_.datasets_of(c), true};
  }
  return {layout_.cells(), layout_.datasets(), false};
}

StudyProgress::Totals StudyRunner::totals() const {
  StudyProgress::Totals t;
  // One cell by hand (--cell) does its datasets, its task's spectra and the
  // cell, and its progress and ETA are of that work, not of the whole study.
  const auto [cells, datasets, one_cell] = part_work();
  // collects; the spectra per task, and the whole study's export per task
  t.stages = static_cast<int>(datasets.size() + (one_cell ? 1 : 2 * c_.tasks.size()));
  for (const DatasetRef& d : datasets) t.work += collect_cost(d.task);
  for (const Cell& c : cells) {
    const size_t curve = c_.eval_epochs(c.task).size();
    const int after = evaluations_after_curve(c);
    t.stages += static_cast<int>(1 + curve) + after;
    t.work += train_cost(c.task) + cost_.eval(rollouts(curve_seeds())) * static_cast<double>(curve) +
              cost_.eval(c_.rollouts) * after;
  }
  return t;
}

std::vector<double> StudyRunner::holds(const Cell& cell) const {
  // The ablations are of a cell's first training run.
  if (!ablation() || cell.training_seed > 0 || cell.camera != robot::mjcf::kEgoCamera ||
      !spaces::by_name(cell.space).viewpoint_arm) {
    return {};
  }
  double t = 2.0;
  {
    const std::lock_guard lock(data_mutex_);
    const auto known = first_view_s_.find(cell.task);
    if (known != first_view_s_.end()) {
      t = known->second;
    } else if (const double held = held_on_disk(cell); held > 0) {
      t = held;  // a clone of the study, without its data: T as its evaluations used it
    }
  }
  return t > 0 ? std::vector<double>{0.0, t} : std::vector<double>{0.0};
}

double StudyRunner::held_on_disk(const Cell& cell) const {
  const fs::path evals = layout_.run_dir(cell) / "eval";
  if (!fs::is_directory(evals)) return 0;
  for (const auto& entry : fs::directory_iterator(evals)) {
    if (const double t = eval::hold_after_of_folder_name(entry.path().filename().string()); t > 0) return t;
  }
  return 0;
}

std::vector<eval::Ablation> StudyRunner::ablations(const Cell& cell) const {
  std::vector<eval::Ablation> out;
  for (double t : holds(cell)) out.push_back({{eval::ViewpointMode::hold, t}, eval::ImageContent::seen});
  if (cell.training_seed > 0 || cell.camera != robot::mjcf::kEgoCamera) return out;
  for (const std::string& name : c_.ablations) {
    const eval::Ablation a = study_ablation(name);
    if (a.viewpoint.mode != eval::ViewpointMode::follow && !spaces::by_name(cell.space).viewpoint_arm) continue;
    out.push_back(a);
  }
  return out;
}

bool StudyRunner::saves_test_rollouts(const Cell& cell) const {
  const auto all = ablations(cell);
  return std::any_of(all.begin(), all.end(), [](const eval::Ablation& a) { return a.image == eval::ImageContent::other_rollout; });
}

double StudyRunner::train_cost(const std::string& task) const {
  long steps = 0;
  {
    const std::lock_guard lock(data_mutex_);
    if (const auto known = dataset_steps_.find(task); known != dataset_steps_.end()) steps = known->second;
  }
  return cost_.train(task, steps);
}

int StudyRunner::chosen_epoch(const Cell& c) const {
  if (!c_.validated()) return c_.epochs_for(c.task);
  std::vector<analysis::EvalPoint> curve;
  for (int epoch : c_.eval_epochs(c.task)) {
    const fs::path file = layout_.summary(c, epoch, {}, EvalSeeds::validation);
    if (!fs::exists(file)) return 0;
    curve.push_back(eval_point(file));
  }
  return chosen_on(c.task, curve);
}

int StudyRunner::chosen_on(const std::string& task, const std::vector<analysis::EvalPoint>& curve) const {
  if (!c_.validated()) return c_.epochs_for(task);
  if (curve.size() < c_.eval_epochs(task).size()) return 0;
  return analysis::chosen_epoch(curve);
}

bool StudyRunner::evaluated(const Cell& c) const {
  for (int epoch : c_.eval_epochs(c.task)) {
    if (!fs::exists(layout_.summary(c, epoch, {}, curve_seeds()))) return false;
  }
  const int chosen = chosen_epoch(c);
  if (!fs::exists(layout_.summary(c, chosen))) return false;
  for (const eval::Ablation& a : ablations(c)) {
    if (!fs::exists(layout_.summary(c, chosen, a))) return false;
  }
  return true;
}

bool StudyRunner::task_finished(const analysis::TaskResult& t) const {
  for (const analysis::CellResult& c : t.cells) {
    if (!c.test) return false;
  }
  return !t.cells.empty();
}

fs::path StudyRunner::final_checkpoint(const fs::path& run, const std::string& task) const {
  return policy::epoch_checkpoint(run, c_.epochs_for(task));
}

int StudyRunner::cell_threads() const {
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()) / workers());
}

int StudyRunner::part_threads() const {
  return o_.threads > 0 ? o_.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

int StudyRunner::workers() const {
  return std::max(1, std::min<int>(c_.workers, static_cast<int>(layout_.cells().size())));
}

std::unique_ptr<StageLock> StudyRunner::lock_stage(const std::string& name) {
  auto lock = StageLock::acquire(layout_.lock(name), stop_, [&](const std::string& holder) {
    progress_.event(name + ": waiting for " + holder + ", who runs it");
  });
  if (!lock) throw Interrupted{};
  return lock;
}

void StudyRunner::child(const std::string& stage, double cost, const std::vector<std::string>& args,
                        const fs::path& log, const std::function<std::pair<std::string, double>()>& status,
                        double earlier_s) {
  // What an interrupted child finished before (a resumed training's epochs) is
  // done, but reused: counting it as this run's work would inflate the rate.
  const double resumed = cost * std::clamp(status().second, 0.0, 1.0);
  progress_.add_reused_work(resumed);
  progress_.event(stage, stage, resumed);
  const auto t0 = std::chrono::steady_clock::now();
  const int code = run_child(program_, args, log, /*passive=*/c_.workers > 1, stop_, [&] {
    const auto [text, fraction] = status();
    progress_.event(stage + " " + text, stage, cost * std::clamp(fraction, 0.0, 1.0));
  });
  if (code == kInterrupted || (stopping() && code != 0)) throw Interrupted{};
  if (code != 0) {
    throw std::runtime_error(stage + " failed (exit " + std::to_string(code) + "): " + last_line(log) + " (log: " +
                             log.string() + ")");
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  progress_.finished(stage, earlier_s + seconds, false, cost);
}

void StudyRunner::prepare() {
  for (const Cell& c : layout_.cells()) {
    try {
      observation::check_camera(policy_.obs, spaces::by_name(c.space), c.camera);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("cell {" + c.task + ", " + c.space + ", " + c.camera + "}: " + e.what());
    }
  }
  // study.yaml keeps how many cells run at once, so that a resume from it runs
  // as many, but a resume with other workers is the same study: they are left
  // out of the comparison. They set the threads each cell gets, and with them
  // a training's bits, so each stage's stamp records those threads.
  const auto settings = [](StudyConfig c) {
    c.workers = 1;
    return to_yaml(c);
  };
  const std::string yaml = to_yaml(c_);
  const fs::path config = o_.out / "study.yaml";
  // Compared as settings, not as text: a key added to lookat since the study
  // began reads as its default and does not stop the study from resuming.
  const auto stored_settings = [&] {
    try {
      return settings(parse_study_config(read_text(config), config.string()));
    } catch (const std::invalid_argument&) {
      return std::string();  // damaged or from an unknown version: another configuration
    }
  };
  if (o_.part == StudyPart::cell || o_.part == StudyPart::report || o_.part == StudyPart::report_only) {
    // The parts of a cluster's study run on the folder its prepare step made.
    if (!fs::exists(config)) {
      throw std::runtime_error(o_.out.string() + " holds no study.yaml: prepare the study first (lookat study --slurm, "
                               "or a local lookat study run)");
    }
    if (o_.force) throw std::invalid_argument("--force cannot be used with --cell or --report");
  }
  const int cells = static_cast<int>(layout_.cells().size());
  if (o_.part == StudyPart::cell && (o_.cell < 0 || o_.cell >= cells)) {
    throw std::invalid_argument("--cell " + std::to_string(o_.cell) + " is out of range: this study has " +
                                std::to_string(cells) + " cells, numbered 0 to " + std::to_string(cells - 1));
  }
  if (fs::exists(config) && stored_settings() != settings(c_)) {
    if (!o_.force) {
      throw std::runtime_error(o_.out.string() + " holds a study with another configuration (see its study.yaml); "
                               "use the same config to resume it, another --out, or --force to start it again");
    }
    // Everything the study made, its exported policies too: a policy left
    // there would pass for the new study's export of the same cell.
    for (const char* owned : {"data", "freq", "runs", "retrain", "policies", "logs", "timings.json", "stages.json",
                              "binary.json", "bin", "REPORT.md"}) {
      fs::remove_all(o_.out / owned);
    }
    for (const auto& t : c_.tasks) fs::remove(o_.out / ("success_" + t + ".png"));
  }
  // A report runs nothing: it makes no folder, freezes no binary, stamps no stage.
  const bool runs_stages = o_.part != StudyPart::report_only;
  if (runs_stages) {
    for (const char* folder : {"data", "freq", "runs", "logs"}) fs::create_directories(o_.out / folder);
  }
  base::write_file_atomically(config, yaml, true);
  progress_.load_timings();
  if (!runs_stages) {
    program_ = o_.program;
    return;
  }
  // The parts run the copy the prepare step froze (copying it again while
  // other parts run it would race); a whole study freezes its own.
  const fs::path frozen = o_.out / "bin" / "lookat";
  const bool part_of_many = o_.part == StudyPart::cell || o_.part == StudyPart::report;
  BinaryIdentity identity;
  if (part_of_many && fs::exists(frozen)) {
    program_ = frozen;
    identity = identify(frozen);  // this host's CPU
  } else {
    const std::string resume = "study --config " + (o_.out / "study.yaml").string() + " --out " + o_.out.string();
    std::tie(program_, identity) = freeze_binary(o_.program, o_.out, o_.allow_binary_change, resume);
  }
  // Each stage made from now on: by this binary, on this CPU, at the cells' precision.
  nlohmann::ordered_json stamp = identity.to_json();
  stamp["precision"] = policy::to_string(policy::resolved_precision(policy_));
  stamp["threads"] = o_.part == StudyPart::cell ? part_threads() : cell_threads();
  progress_.stamp_stages(o_.out / "stages.json", stamp);
}

void StudyRunner::run_all() {
  for (const DatasetRef& d : layout_.datasets()) collect(d);
  for (const auto& task : c_.tasks) {
    if (!layout_.cells_of(task).empty()) frequency(task);
  }
  // Cells in parallel: each worker takes the next cell; libtorch threads are
  // shared out. After the cells come the tasks' exports, so that a worker whose
  // cells are done exports (and, in a clone, retrains) a finished task's best
  // beside the last cells; a task whose cells still run is exported after them.
  const std::vector<Cell>& cells = layout_.cells();
  const int threads = cell_threads();
  run_in_pool(workers(), cells.size() + c_.tasks.size(), [&](size_t i) {
    if (i < cells.size()) return cell(cells[i], threads);
    for (const analysis::TaskResult& t : gather().tasks) {
      if (t.task == c_.tasks[i - cells.size()] && task_finished(t)) export_best(t);
    }
  });
  for (const analysis::TaskResult& t : gather().tasks) export_best(t);  // the rest
  // The best cells' further runs, once the best is known.
  const std::vector<Cell> further = best_further_runs();
  for (const Cell& c : further) {
    progress_.add_planned_work(train_cost(c.task) + cost_.eval(rollouts(curve_seeds())) * c_.eval_epochs(c.task).size() +
                               cost_.eval(c_.rollouts));
  }
  run_in_pool(std::max(1, std::min<int>(c_.workers, static_cast<int>(further.size()))), further.size(),
              [&](size_t i) { cell(further[i], threads); });
}

std::vector<Cell> StudyRunner::best_further_runs() const {
  std::vector<Cell> out;
  if (!c_.seeds_best()) return out;
  for (const analysis::TaskResult& t : gather().tasks) {
    const analysis::CellResult* best = analysis::best_cell(t);
    if (!task_finished(t) || !best) continue;
    const Cell first{t.task, best->space, best->camera, 0, best->rotation_frame};
    if (layout_.runs_of(first).size() > 1 || c_.training_seeds < 2) continue;  // seeded already
    for (const Cell& c : c_.further_runs(first)) out.push_back(c);
  }
  return out;
}

StudyResult StudyRunner::run() {
  StudyResult result;
  prepare();
  if (o_.part == StudyPart::prepare) return result;
  try {
    switch (o_.part) {
      case StudyPart::all:
      case StudyPart::prepare:
        run_all();
        break;
      case StudyPart::cell: {
        const PartWork work = part_work();
        for (const DatasetRef& d : work.datasets) collect(d);
        frequency(work.cells.front().task);
        cell(work.cells.front(), part_threads());
        break;
      }
      case StudyPart::report:
        // T of the ablation is read from the data, as a run of the whole study does.
        for (const DatasetRef& d : layout_.datasets()) {
          if (fs::exists(layout_.dataset(d))) collect(d);
        }
        for (const analysis::TaskResult& t : gather().tasks) {
          if (task_finished(t)) export_best(t);
        }
        break;
      case StudyPart::report_only:
        for (const DatasetRef& d : layout_.datasets()) {
          if (fs::exists(layout_.dataset(d))) collect(d);  // T of the ablation, where the data are here
        }
        break;
    }
  } catch (const Interrupted&) {
    result.interrupted = true;
  }
  const analysis::StudyReport report = write_report();
  result.stages_run = progress_.stages_run();
  result.stages_reused = progress_.stages_reused();
  result.report = o_.out / "REPORT.md";
  result.table = analysis::table_one_text(report);
  {
    const std::lock_guard lock(export_mutex_);
    result.warnings = warnings_;
  }
  return result;
}

StudyResult run_study(const StudyOptions& options, const std::function<void(const StudyEvent&)>& on_event,
                      const std::function<bool()>& stop) {
  return StudyRunner(options, on_event, stop).run();
}

}  // namespace lookat::study
