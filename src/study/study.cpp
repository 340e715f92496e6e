#include "study/study.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <cmath>
#include <fstream>
#include <map>
#include <mutex>
#include <numeric>
#include <set>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "analysis/frequency.h"
#include "analysis/report.h"
#include "analysis/viewpoint.h"
#include "data/atomic_file.h"
#include "data/dataset.h"
#include "data/json_file.h"
#include "data/kill_point.h"
#include "eval/viewpoint.h"
#include "expert/collect.h"
#include "observation/observation.h"
#include "policy/config.h"
#include "robot/mjcf.h"
#include "spaces/spaces.h"
#include "study/child_process.h"
#include "study/stage_lock.h"

namespace lookat::study {
namespace fs = std::filesystem;
namespace {

using Clock = std::chrono::steady_clock;

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

long count_lines(const fs::path& path) {
  std::ifstream in(path);
  return std::count(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>(), '\n');
}

/// One field of each epoch a run's metrics.jsonl records (none without the
/// file; a torn last line is skipped).
std::vector<double> per_epoch(const fs::path& metrics, const std::string& field) {
  std::ifstream in(metrics);
  std::vector<double> values;
  for (std::string line; std::getline(in, line);) {
    const nlohmann::json m = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
    if (m.is_object() && m.contains(field) && m[field].is_number()) values.push_back(m[field].get<double>());
  }
  return values;
}

/// The training time of the epochs a run's metrics.jsonl records (0 without one).
double seconds_trained(const fs::path& metrics) {
  const std::vector<double> seconds = per_epoch(metrics, "epoch_s");
  return std::accumulate(seconds.begin(), seconds.end(), 0.0);
}

std::string last_line(const fs::path& path) {
  std::istringstream in(read_text(path));
  std::string line, last;
  while (std::getline(in, line)) {
    // progress bars redraw with \r: keep the text after the last one
    const size_t cr = line.find_last_of('\r');
    if (cr != std::string::npos) line = line.substr(cr + 1);
    if (!line.empty()) last = line;
  }
  return last;
}

struct Interrupted {};

// How a camera shows in file and stage names: nothing for the ego camera (so
// that studies without explicit cells keep their names), "_overview" etc.
std::string camera_suffix(const std::string& camera) {
  if (camera == robot::mjcf::kEgoCamera) return "";
  return "_" + data::camera_file_name(camera);
}
std::string camera_stage(const std::string& camera) { return camera == robot::mjcf::kEgoCamera ? "" : " @" + camera; }

analysis::EvalPoint eval_point(const fs::path& file) {
  const nlohmann::json s = data::read_json_file(file, "delete its eval folder and rerun the study");
  const auto number = [](const nlohmann::json& v) { return v.is_null() ? NAN : v.get<double>(); };  // null: no success
  analysis::EvalPoint e{s.at("epoch"), s.at("episodes"), s.at("success_rate"), s.at("success_ci95")[0],
                        s.at("success_ci95")[1], number(s.at("duration_mean_steps")), number(s.at("duration_std_steps"))};
  if (s.contains("success_rate_within_paper_limit")) e.success_paper_limit = s.at("success_rate_within_paper_limit");
  if (s.contains("visible_fraction")) e.target_in_view = number(s.at("visible_fraction"));  // newer evaluations
  return e;
}

// A path as the report shows it: from the repository's root when the study
// lies in a git work tree (results/cpu/policies/...), else from the study.
std::string shown_path(const fs::path& path, const fs::path& study) {
  const fs::path absolute = fs::weakly_canonical(path);
  for (fs::path dir = absolute.parent_path(); dir != dir.root_path(); dir = dir.parent_path()) {
    if (fs::exists(dir / ".git")) return fs::relative(absolute, dir).string();
  }
  return fs::relative(absolute, fs::weakly_canonical(study)).string();
}

// The cost model of the progress bar and its ETA, in seconds on the 2-core
// development machine with two cells side by side: the privileged constants
// fitted to the privileged study's logs, the image factors to the cpu image
// study's first cells (2026-12-15: 276 s per 1000 steps of 64 samples, 4.3 ms a
// sample; 50 rollouts in 106-148 s). Only the ETA depends on them.
constexpr double kCollectSecondsPerDemo = 0.5;    // an expert demonstration with small images
constexpr double kCollectSecondsPerDemo96 = 2.0;  // with 96-pixel images (the cpu study: 1.7-2.2 s)
constexpr double kTrainSecondsPerSample = 1.3e-3;  // one training sample (a window) in privileged state
constexpr double kImageSampleFactor = 3.3;         // an image sample (encoder, images in the batch) against that
constexpr double kEvalSecondsPerRollout = 0.6;     // one closed-loop rollout in privileged state
constexpr double kImageRolloutFactor = 4.0;        // an image rollout (ego renders, encoder) against that
constexpr long kEstimatedStepsPerDemo = 300;       // before the dataset exists
// How far a retrained cell's epoch losses may stray from the recorded ones,
// relative: the same binary on the same CPU reproduces them to the bit; more
// than this is another run.
constexpr double kRetrainLossTolerance = 1e-6;

class Study {
 public:
  Study(const StudyOptions& o, const std::function<void(const StudyEvent&)>& on_event, const std::function<bool()>& stop)
      : o_(o), c_(o.config), model_(robot::required(o.model, "lookat study")), on_event_(on_event), stop_(stop) {}

  StudyResult run();

 private:
  /// A task's demonstrations with one camera's images.
  struct Dataset {
    std::string task, camera;
  };
  fs::path dataset(const std::string& task, const std::string& camera) const {
    if (given_dataset(task)) return c_.datasets.at(task);
    return o_.out / "data" / (task + camera_suffix(camera) + ".h5");
  }
  bool given_dataset(const std::string& task) const { return c_.datasets.count(task) > 0; }
  /// The datasets the cells need, in the cells' order.
  std::vector<Dataset> datasets() const {
    std::vector<Dataset> out;
    for (const Cell& c : cells_) {
      const bool known = std::any_of(out.begin(), out.end(),
                                     [&](const Dataset& d) { return d.task == c.task && d.camera == c.camera; });
      if (!known) out.push_back({c.task, c.camera});
    }
    return out;
  }
  std::vector<Cell> cells_of(const std::string& task) const {
    std::vector<Cell> out;
    for (const Cell& c : cells_) {
      if (c.task == task) out.push_back(c);
    }
    return out;
  }
  /// The camera whose dataset the task's spectra are taken from: its first cell's.
  std::string spectra_camera(const std::string& task) const { return cells_of(task).front().camera; }
  static std::string cell_name(const Cell& c) { return c.task + "_" + c.space + camera_suffix(c.camera); }
  static std::string cell_stage(const Cell& c) { return c.task + " " + c.space + camera_stage(c.camera); }
  fs::path freq_dir(const std::string& task) const { return o_.out / "freq" / task; }
  fs::path run_dir(const Cell& c) const { return o_.out / "runs" / cell_name(c); }
  static fs::path summary_in(const fs::path& run, int epoch, const eval::Viewpoint& viewpoint = {}) {
    return run / "eval" / eval::eval_folder_name("epoch_" + std::to_string(epoch), viewpoint) / "summary.json";
  }
  fs::path summary(const Cell& c, int epoch, const eval::Viewpoint& viewpoint = {}) const {
    return summary_in(run_dir(c), epoch, viewpoint);
  }
  fs::path retrain_dir(const Cell& c) const { return o_.out / "retrain" / cell_name(c); }
  fs::path policy_dir(const Cell& c) const { return o_.out / "policies" / cell_name(c); }
  int stages_total() const {
    int n = static_cast<int>(datasets().size() + 2 * c_.tasks.size());  // collects; freq and export per task
    for (const Cell& c : cells_) n += static_cast<int>(1 + c_.eval_epochs(c.task).size() + holds(c).size());
    return n;
  }
  /// The viewpoint ablation runs when the policy sees through the moving
  /// camera: held from the start, and after the demonstrator's first view (T,
  /// known once the task's data exist; 2 s stands in before). A fixed-camera
  /// cell has no viewpoint to hold.
  bool ablation() const { return c_.viewpoint_ablation && policy::through_camera(policy_.obs); }
  std::vector<double> holds(const Cell& cell) const {
    if (!ablation() || cell.camera != robot::mjcf::kEgoCamera || !spaces::by_name(cell.space).viewpoint_arm) return {};
    const std::string& task = cell.task;
    const auto known = first_view_s_.find(task);
    const double t = known != first_view_s_.end() ? known->second : 2.0;
    return t > 0 ? std::vector<double>{0.0, t} : std::vector<double>{0.0};
  }
  // What a stage costs, in rough seconds (see the constants above), so that
  // progress and its ETA weigh a training and a rollout as they are, not as
  // one stage each.
  double collect_cost(const std::string& task) const {
    // Rendering grows with the image's pixels.
    const double pixels = std::pow(c_.image_size / 96.0, 2);
    const double per_demo = kCollectSecondsPerDemo + (kCollectSecondsPerDemo96 - kCollectSecondsPerDemo) * pixels;
    return given_dataset(task) ? 0.0 : per_demo * c_.demos_for(task);
  }
  double train_cost(const std::string& task) const {
    const double per_sample = kTrainSecondsPerSample * (image_mode() ? kImageSampleFactor : 1.0);
    return per_sample * training_samples(task);
  }
  double eval_cost() const { return kEvalSecondsPerRollout * (image_mode() ? kImageRolloutFactor : 1.0) * c_.rollouts; }
  /// The samples a cell's training draws: its steps times the batch. The steps
  /// of an epoch over the dataset are known once it exists; before, an estimate
  /// of kEstimatedStepsPerDemo a demo.
  double training_samples(const std::string& task) const {
    const auto known = dataset_steps_.find(task);
    const long windows = known != dataset_steps_.end() ? known->second : kEstimatedStepsPerDemo * c_.demos_for(task);
    return static_cast<double>(policy::steps_per_epoch(policy_, windows)) * policy_.batch_size * c_.epochs_for(task);
  }
  bool image_mode() const { return policy_.obs == policy::ObsMode::image; }
  double work_total() const {
    double w = extra_work_;
    for (const Dataset& d : datasets()) w += collect_cost(d.task);
    for (const Cell& c : cells_) {
      w += train_cost(c.task) + eval_cost() * (c_.eval_epochs(c.task).size() + holds(c).size());
    }
    return w;
  }

  void prepare();
  void collect(const Dataset& d);
  void frequency(const std::string& task);
  void cell(const Cell& c, int threads);
  void train(const Cell& c, int threads);
  void evaluate(const Cell& c, int epoch, int threads, const eval::Viewpoint& viewpoint = {});
  void evaluate_run(const Cell& c, const fs::path& run, const std::string& stage, int epoch, int threads,
                    const eval::Viewpoint& viewpoint, int videos);
  void export_best(const analysis::TaskResult& task);
  void train_into(const Cell& c, const fs::path& run, const std::string& stage, int threads);
  fs::path retrain(const Cell& c);
  std::string retrain_difference(const Cell& c) const;
  fs::path final_checkpoint(const fs::path& run, const std::string& task) const {
    return policy::epoch_checkpoint(run, c_.epochs_for(task));
  }
  /// Whether every evaluation of a cell (each evaluated epoch, each held viewpoint) is done.
  bool evaluated(const Cell& c) const {
    for (int epoch : c_.eval_epochs(c.task)) {
      if (!fs::exists(summary(c, epoch))) return false;
    }
    for (double t : holds(c)) {
      if (!fs::exists(summary(c, c_.epochs_for(c.task), {true, t}))) return false;
    }
    return true;
  }
  /// libtorch threads of a cell when the study's workers share the machine.
  int cell_threads() const { return std::max(1, static_cast<int>(std::thread::hardware_concurrency()) / workers()); }
  /// Cells run at once: the config's workers, no more than there are cells.
  int workers() const { return std::max(1, std::min<int>(c_.workers, static_cast<int>(cells_.size()))); }
  /// status: what the child has done, as text and as a fraction of the stage
  /// earlier_s: the time an interrupted run of this stage spent before, so
  /// that its wall time counts every invocation
  void child(const std::string& stage, double cost, const std::vector<std::string>& args, const fs::path& log,
             const std::function<std::pair<std::string, double>()>& status, double earlier_s = 0);
  analysis::StudyReport gather() const;
  analysis::StudyReport write_report() {
    const std::lock_guard lock(report_mutex_);  // cells finish in parallel; one writer at a time
    // One cell of a cluster's study leaves the report to the report job:
    // runners on several hosts would overwrite each other's plots.
    if (o_.part == StudyPart::cell) return {};
    analysis::StudyReport report = gather();
    analysis::write_report(o_.out, report);
    return report;
  }

  /// A message; with `running_stage`, also the work that stage's child has
  /// done so far (cells in parallel each count theirs).
  void event(const std::string& message, const std::string& running_stage = "", double running_work = 0) {
    const std::lock_guard lock(mutex_);
    if (!running_stage.empty()) running_[running_stage] = running_work;
    double running = 0;
    for (const auto& [stage, work] : running_) running += work;
    StudyEvent e;
    e.stages_done = done_;
    e.stages_total = stages_total();
    e.stages_reused = result_.stages_reused;
    e.stage = message;
    e.work_total = work_total();
    e.work_done = std::min(e.work_total, work_done_ + running);
    e.work_reused = work_reused_;
    on_event_(e);
  }
  void finished(const std::string& stage, double seconds, bool reused, double cost) {
    {
      const std::lock_guard lock(mutex_);
      ++done_;
      running_.erase(stage);
      work_done_ += cost;
      if (reused) work_reused_ += cost;
      (reused ? result_.stages_reused : result_.stages_run) += 1;
      if (!reused) record_timing(stage, seconds);
    }
    event(stage + (reused ? " (done before)" : " done"));
    if (!reused) data::kill_point("study-stage");
  }
  bool stopping() const { return stop_(); }

  /// Holds the stage's lock (study/stage_lock.h) while the returned object
  /// lives: what another runner finished meanwhile is then found on disk and
  /// reused. Each stage takes its own, first thing.
  std::unique_ptr<StageLock> lock_stage(const std::string& name) {
    auto lock = StageLock::acquire(o_.out / "locks" / (name + ".lock"), stop_, [&](const std::string& holder) {
      event(name + ": waiting for " + holder + ", who runs it");
    });
    if (!lock) throw Interrupted{};
    return lock;
  }
  /// timings.json merged with what other runners of the study wrote (callers hold mutex_).
  /// The file wins over what this runner read when it started: another runner
  /// may have run a stage again since (a cell trained anew in a clone).
  void record_timing(const std::string& stage, double seconds) {
    const fs::path file = o_.out / "timings.json";
    const auto lock = StageLock::acquire(o_.out / "locks" / "timings.lock", [] { return false; }, [](const std::string&) {});
    if (fs::exists(file)) {
      auto merged = data::read_json_file<nlohmann::ordered_json>(file, "delete it to rerun the study's timings from here on");
      for (const auto& [name, value] : timings_.items()) {
        if (!merged.contains(name)) merged[name] = value;
      }
      timings_ = std::move(merged);
    }
    timings_[stage] = seconds;
    data::write_file_atomically(file, timings_.dump(2) + "\n", true);
  }
  /// The datasets a cell needs: its own, and the one of its task's spectra.
  std::vector<Dataset> datasets_of(const Cell& c) const {
    std::vector<Dataset> out{{c.task, c.camera}};
    const std::string spectra = spectra_camera(c.task);
    if (spectra != c.camera) out.push_back({c.task, spectra});
    return out;
  }
  static std::string dataset_name(const Dataset& d) { return d.task + camera_suffix(d.camera); }
  /// Whether every evaluation of a task's cells is done.
  bool task_finished(const analysis::TaskResult& t) const {
    for (const analysis::CellResult& c : t.cells) {
      if (c.evals.size() != c_.eval_epochs(t.task).size()) return false;
    }
    return !t.cells.empty();
  }
  void run_all();

  const robot::RobotModel& model() const { return model_; }

  const StudyOptions& o_;
  const StudyConfig& c_;
  const robot::RobotModel& model_;
  const std::function<void(const StudyEvent&)>& on_event_;
  const std::function<bool()>& stop_;
  mutable std::mutex mutex_;
  std::mutex report_mutex_;
  int done_ = 0;
  double work_done_ = 0, work_reused_ = 0;  // in the units of work_total()
  double extra_work_ = 0;                     // retraining found to be needed (callers hold mutex_)
  std::set<std::string> exported_;            // tasks whose export this run has seen to
  std::map<std::string, double> running_;     // stage -> work its child has done so far
  // task -> its dataset's steps; written only while the datasets are collected,
  // before cells run in parallel
  std::map<std::string, long> dataset_steps_;
  std::map<std::string, double> first_view_s_;  // task -> T of the viewpoint ablation; as dataset_steps_
  const policy::PolicyConfig policy_ = c_.policy_config();  // the preset with the overrides
  const std::vector<Cell> cells_ = c_.cell_list();
  fs::path program_;  // the frozen copy of the binary the children run
  nlohmann::ordered_json timings_ = nlohmann::ordered_json::object();  // in the order the stages ran
  StudyResult result_;
};

void Study::prepare() {
  for (const Cell& c : cells_) {
    try {
      observation::check_camera(policy_.obs, spaces::by_name(c.space), c.camera);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("cell {" + c.task + ", " + c.space + ", " + c.camera + "}: " + e.what());
    }
  }
  StudyConfig fixed = c_;
  fixed.workers = 1;  // how many cells run at once does not change the results
  const std::string yaml = to_yaml(fixed);
  const fs::path config = o_.out / "study.yaml";
  // Compared as settings, not as text: a key added to lookat since the study
  // began reads as its default and does not stop the study from resuming.
  const auto stored_yaml = [&] {
    try {
      return to_yaml(parse_study_config(read_text(config), config.string()));
    } catch (const std::invalid_argument&) {
      return std::string();  // damaged or from an unknown version: another configuration
    }
  };
  if (o_.part == StudyPart::cell || o_.part == StudyPart::report) {
    // The parts of a cluster's study run on the folder its prepare step made.
    if (!fs::exists(config)) {
      throw std::runtime_error(o_.out.string() + " holds no study.yaml: prepare the study first (lookat study --slurm, "
                               "or a local lookat study run)");
    }
    if (o_.force) throw std::invalid_argument("--force cannot be used with --cell or --report");
  }
  if (o_.part == StudyPart::cell && (o_.cell < 0 || o_.cell >= static_cast<int>(cells_.size()))) {
    throw std::invalid_argument("--cell " + std::to_string(o_.cell) + " is out of range: this study has " +
                                std::to_string(cells_.size()) + " cells, numbered 0 to " + std::to_string(cells_.size() - 1));
  }
  if (fs::exists(config) && stored_yaml() != yaml) {
    if (!o_.force) {
      throw std::runtime_error(o_.out.string() + " holds a study with another configuration (see its study.yaml); "
                               "use the same config to resume it, another --out, or --force to start it again");
    }
    for (const char* owned : {"data", "freq", "runs", "logs", "timings.json", "REPORT.md"}) fs::remove_all(o_.out / owned);
    for (const auto& t : c_.tasks) fs::remove(o_.out / ("success_" + t + ".png"));
  }
  for (const char* folder : {"data", "freq", "runs", "logs"}) fs::create_directories(o_.out / folder);
  data::write_file_atomically(config, yaml, true);
  if (fs::exists(o_.out / "timings.json")) timings_ = data::read_json_file<nlohmann::ordered_json>(o_.out / "timings.json", "delete it to rerun the study's timings from here on");
  // The parts run the copy the prepare step froze (copying it again while
  // other parts run it would race); a whole study freezes its own.
  const fs::path frozen = o_.out / "bin" / "lookat";
  const bool part_of_many = o_.part == StudyPart::cell || o_.part == StudyPart::report;
  program_ = part_of_many && fs::exists(frozen) ? frozen : freeze_program(o_.program, frozen);
}

void Study::collect(const Dataset& d) {
  const auto lock = lock_stage("collect_" + dataset_name(d));
  const std::string& task = d.task;
  const std::string stage = task + camera_stage(d.camera) + " collect";
  const fs::path file = dataset(task, d.camera);
  const auto note_dataset_steps = [&] {
    const long steps = data::DatasetReader(file).info().total_steps;
    // T of the ablation: from the demonstrations whose camera moves.
    const bool moving = d.camera == robot::mjcf::kEgoCamera;
    const double first_view = ablation() && moving ? analysis::first_view_time_s(file, model()) : 0.0;
    const std::lock_guard lock(mutex_);
    dataset_steps_.emplace(task, steps);  // the first dataset's; the others' differ little
    if (moving) first_view_s_[task] = first_view;
  };
  if (given_dataset(task)) {  // one's own: checked, never collected
    if (!fs::exists(file)) {
      throw std::runtime_error("datasets: " + file.string() + " (the demonstrations of " + task +
                               ") does not exist; record it (lookat teleop, lookat collect) or fix the path");
    }
    const data::DatasetInfo info = data::DatasetReader(file).info();
    const auto refuse = [&](const std::string& what) {
      throw std::runtime_error("datasets: " + file.string() + " " + what);
    };
    if (info.task != task) refuse("holds task " + info.task + ", not " + task);
    if (info.camera != d.camera) refuse("has " + info.camera + " images, and a cell of " + task + " needs " + d.camera);
    if (policy::through_camera(policy_.obs) && (info.image_width != c_.image_size || info.image_height != c_.image_size)) {
      refuse("has " + std::to_string(info.image_width) + "x" + std::to_string(info.image_height) +
             " images, and the study's image_size is " + std::to_string(c_.image_size));
    }
    note_dataset_steps();
    return finished(stage, 0, true, 0);
  }
  if (fs::exists(file)) {
    note_dataset_steps();
    return finished(stage, 0, true, collect_cost(task));
  }
  event(stage);
  const auto t0 = Clock::now();
  expert::CollectOptions co;
  co.task = task;
  co.model = &model();
  co.episodes = c_.demos_for(task);
  co.seed = static_cast<std::uint64_t>(c_.collect_seed);
  co.out = file;
  co.camera = d.camera;
  co.image_width = co.image_height = c_.image_size;
  co.workers = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  co.resume = fs::exists(expert::parts_folder(co.out));
  const expert::CollectResult r = expert::collect(
      co,
      [&](const expert::CollectProgress& p) {
        event(stage + " " + std::to_string(p.successes) + "/" + std::to_string(p.target) + " demos", stage,
              collect_cost(task) * p.successes / std::max(1, p.target));
      },
      stop_);
  if (r.interrupted) throw Interrupted{};
  note_dataset_steps();
  finished(stage, std::chrono::duration<double>(Clock::now() - t0).count(), false, collect_cost(task));
}

void Study::frequency(const std::string& task) {
  const auto lock = lock_stage("freq_" + task);
  const std::string stage = task + " freq";
  if (fs::exists(analysis::frequency_files(freq_dir(task)).json)) return finished(stage, 0, true, 0);
  event(stage);
  const auto t0 = Clock::now();
  // On the task's first dataset, in the spaces of its cells.
  std::vector<std::string> task_spaces;
  for (const Cell& c : cells_of(task)) {
    if (std::find(task_spaces.begin(), task_spaces.end(), c.space) == task_spaces.end()) task_spaces.push_back(c.space);
  }
  const analysis::FrequencyAnalysis a =
      analysis::analyse_dataset(dataset(task, spectra_camera(task)), task_spaces, model());
  // hfc.json is written last (after spectrum.csv): its presence marks the stage finished.
  analysis::write_frequency_outputs(a, freq_dir(task), /*force=*/true);
  finished(stage, std::chrono::duration<double>(Clock::now() - t0).count(), false, 0);
}

void Study::child(const std::string& stage, double cost, const std::vector<std::string>& args, const fs::path& log,
                  const std::function<std::pair<std::string, double>()>& status, double earlier_s) {
  // What an interrupted child finished before (a resumed training's epochs) is
  // done, but reused: counting it as this run's work would inflate the rate.
  const double resumed = cost * std::clamp(status().second, 0.0, 1.0);
  {
    const std::lock_guard lock(mutex_);
    work_reused_ += resumed;
  }
  event(stage, stage, resumed);
  const auto t0 = Clock::now();
  const int code = run_child(program_, args, log, /*passive=*/c_.workers > 1, stop_, [&] {
    const auto [text, fraction] = status();
    event(stage + " " + text, stage, cost * std::clamp(fraction, 0.0, 1.0));
  });
  if (code == kInterrupted || (stopping() && code != 0)) throw Interrupted{};
  if (code != 0) {
    throw std::runtime_error(stage + " failed (exit " + std::to_string(code) + "): " + last_line(log) + " (log: " +
                             log.string() + ")");
  }
  finished(stage, earlier_s + std::chrono::duration<double>(Clock::now() - t0).count(), false, cost);
}

void Study::train(const Cell& cell, int threads) {
  const std::string stage = cell_stage(cell) + " train";
  // A cell evaluated at every point needs no training, even where its
  // checkpoints are gone (a clone of a study holds its light outputs only).
  if (fs::exists(final_checkpoint(run_dir(cell), cell.task)) || evaluated(cell)) {
    return finished(stage, 0, true, train_cost(cell.task));
  }
  train_into(cell, run_dir(cell), stage, threads);
}

void Study::train_into(const Cell& cell, const fs::path& run, const std::string& stage, int threads) {
  const std::string& task = cell.task;
  const int epochs = c_.epochs_for(task);
  std::vector<std::string> args{"train", "--data", dataset(task, cell.camera).string(), "--space", cell.space, "--preset", c_.preset,
                                "--epochs", std::to_string(epochs), "--out", run.string()};
  double earlier_s = 0;
  if (policy::can_resume(run)) {
    args.push_back("--resume");
    earlier_s = seconds_trained(run / "metrics.jsonl");
  } else {
    // Stopped before its first epoch, or its checkpoints are gone (a clone):
    // nothing to continue, and its old metrics must not count as work done.
    fs::remove_all(run);
  }
  args.insert(args.end(), c_.overrides.begin(), c_.overrides.end());
  args.push_back("checkpoint_every=" + std::to_string(c_.eval_every));
  args.push_back("threads=" + std::to_string(threads));
  child(stage, train_cost(task), args, o_.out / "logs" / (cell_name(cell) + "_train.log"), [&] {
    const long done = count_lines(run / "metrics.jsonl");
    return std::pair{std::to_string(done) + "/" + std::to_string(epochs) + " epochs", double(done) / epochs};
  }, earlier_s);
}

void Study::evaluate(const Cell& cell, int epoch, int threads, const eval::Viewpoint& viewpoint) {
  const std::string stage = cell_stage(cell) + " eval epoch " + std::to_string(epoch) +
                            (viewpoint.hold ? " " + eval::to_string(viewpoint) : "");
  const bool video = epoch == c_.epochs_for(cell.task) && !viewpoint.hold;
  evaluate_run(cell, run_dir(cell), stage, epoch, threads, viewpoint, video ? c_.videos : 0);
}

void Study::evaluate_run(const Cell& cell, const fs::path& run, const std::string& stage, int epoch, int threads,
                         const eval::Viewpoint& viewpoint, int videos) {
  const fs::path file = summary_in(run, epoch, viewpoint);
  if (fs::exists(file)) return finished(stage, 0, true, eval_cost());
  const fs::path out = file.parent_path();
  std::vector<std::string> args{"eval", run.string(), "--checkpoint", std::to_string(epoch),
                                "--episodes", std::to_string(c_.rollouts), "--seed", std::to_string(c_.eval_seed),
                                "--workers", std::to_string(threads), "--video", std::to_string(videos),
                                "--viewpoint", eval::to_string(viewpoint)};
  if (fs::exists(out / "rollouts.csv")) args.push_back("--resume");
  const std::string log = std::string(run == run_dir(cell) ? "" : "retrain_") + cell_name(cell) + "_eval_" +
                          out.filename().string() + ".log";
  child(stage, eval_cost(), args, o_.out / "logs" / log,
        [&] {
          const long rows = std::max(0L, count_lines(out / "rollouts.csv") - 1);
          return std::pair{std::to_string(rows) + "/" + std::to_string(c_.rollouts) + " rollouts",
                           double(rows) / c_.rollouts};
        });
  write_report();  // so that a long study's results can be read as they come
}

void Study::cell(const Cell& c, int threads) {
  const auto lock = lock_stage("cell_" + cell_name(c));
  train(c, threads);
  for (int epoch : c_.eval_epochs(c.task)) evaluate(c, epoch, threads);
  for (double t : holds(c)) evaluate(c, c_.epochs_for(c.task), threads, {true, t});
}

// The best cell of a finished task, exported for evaluation without its run
// (lookat eval policies/<task>_<space>).
void Study::export_best(const analysis::TaskResult& t) {
  const std::string stage = t.task + " export";
  const analysis::CellResult* best = analysis::best_cell(t);
  if (!best || best->evals.empty()) return;
  const auto stage_lock = lock_stage("export_" + t.task);
  {
    const std::lock_guard guard(mutex_);
    if (!exported_.insert(t.task).second) return;  // by a worker before
  }
  const Cell cell{t.task, best->space, best->camera};
  const fs::path dir = policy_dir(cell);
  if (fs::exists(dir / "policy.json")) return finished(stage, 0, true, 0);
  fs::path run = run_dir(cell);
  if (!fs::exists(final_checkpoint(run, t.task))) {
    run = retrain(cell);
    if (run.empty()) return finished(stage, 0, false, 0);
  }
  for (const Cell& other : cells_of(t.task)) fs::remove_all(policy_dir(other));  // another best before: not kept
  const std::vector<std::string> args{"export", run.string(), "--checkpoint",
                                      std::to_string(t.epochs), "--out", dir.string(), "--force"};
  child(stage, 0, args, o_.out / "logs" / (t.task + "_export.log"), [] { return std::pair{std::string(), 0.0}; });
}

// Where the best cell's checkpoints are gone (a clone of a study), its policy
// is trained again beside the study, in retrain/. The same seed and settings
// give the same run, so where the retraining reproduces the losses the study
// recorded, its policy is the one the report evaluated. Where it does not
// (another binary or CPU), the policy is another run: it is evaluated on its
// own, with the study's rollouts, and ships with those numbers (the report
// and summary.json give them beside the cell's). Returns the run to export.
fs::path Study::retrain(const Cell& cell) {
  const std::string stage = cell_stage(cell) + " retrain";
  const fs::path out = retrain_dir(cell);
  const int epochs = c_.epochs_for(cell.task);
  if (!fs::exists(final_checkpoint(out, cell.task))) {
    {
      const std::lock_guard lock(mutex_);
      extra_work_ += train_cost(cell.task);
    }
    // As many threads as the cell had: the same arithmetic, the same run.
    train_into(cell, out, stage, cell_threads());
  }
  const std::string difference = retrain_difference(cell);
  if (difference.empty()) return out;
  const std::string warning = stage + " does not reproduce the study's run (" + difference +
                              "); its policy is evaluated on its own and ships with those numbers";
  {
    const std::lock_guard lock(mutex_);
    result_.warnings.push_back(warning);
  }
  event("warning: " + warning);
  if (!fs::exists(summary_in(out, epochs))) {
    const std::lock_guard lock(mutex_);
    extra_work_ += eval_cost();
  }
  evaluate_run(cell, out, stage + " eval epoch " + std::to_string(epochs), epochs, cell_threads(), {}, 0);
  return out;
}

// How a finished retrain's losses differ from the study's run; empty: they
// agree, epoch by epoch.
std::string Study::retrain_difference(const Cell& cell) const {
  const std::vector<double> recorded = per_epoch(run_dir(cell) / "metrics.jsonl", "loss");
  const std::vector<double> again = per_epoch(retrain_dir(cell) / "metrics.jsonl", "loss");
  if (recorded.size() != again.size()) {
    return std::to_string(again.size()) + " epochs against the study's " + std::to_string(recorded.size());
  }
  for (size_t e = 0; e < recorded.size(); ++e) {
    if (std::abs(again[e] - recorded[e]) > kRetrainLossTolerance * std::abs(recorded[e])) {
      return "epoch " + std::to_string(e + 1) + " loss " + std::to_string(again[e]) + " against the study's " +
             std::to_string(recorded[e]);
    }
  }
  return {};
}

analysis::StudyReport Study::gather() const {
  analysis::StudyReport r;
  std::string overrides;
  for (const auto& s : c_.overrides) overrides += (overrides.empty() ? "" : " ") + s;
  r.title = "lookat study: " +
            (c_.cells.empty() ? std::to_string(c_.tasks.size()) + " task(s) x " + std::to_string(c_.spaces.size()) + " space(s)"
                              : std::to_string(cells_.size()) + " cells") +
            ", observation: " + policy::describe(policy_.obs);
  std::string epoch_size = "an epoch is one pass over the training windows";
  if (policy_.steps_per_epoch > 0) {
    epoch_size = "an epoch is " + std::to_string(policy_.steps_per_epoch) + " gradient steps of batch " +
                 std::to_string(policy_.batch_size);
  }
  std::string demos, own;
  for (const auto& task : c_.tasks) {
    if (given_dataset(task)) {
      own += (own.empty() ? "" : ", ") + task + " from `" + c_.datasets.at(task) + "`";
    } else {
      demos += (demos.empty() ? "" : ", ") + std::to_string(c_.demos_for(task)) + " (" + task + ")";
    }
  }
  r.setup = (demos.empty() ? "" : "Expert demonstrations: " + demos + ", seeds from " + std::to_string(c_.collect_seed) + "; ") +
            (own.empty() ? "" : "demonstrations of one's own: " + own + "; ") + "policy preset `" + c_.preset + "`" +
            (overrides.empty() ? "" : " with `" + overrides + "`") + "; observation: " +
            policy::describe(policy_.obs) + "; " + epoch_size + "; " + std::to_string(c_.rollouts) +
            " rollouts per evaluation on held-out seeds from " + std::to_string(c_.eval_seed) + ", every " +
            std::to_string(c_.eval_every) + " epochs.";
  int evals_done = 0, evals_total = 0;
  for (const auto& task : c_.tasks) {
    if (cells_of(task).empty()) continue;
    analysis::TaskResult t;
    t.task = task;
    t.epochs = c_.epochs_for(task);
    t.demos = c_.demos_for(task);
    std::map<std::string, double> hfc;
    const fs::path hfc_file = analysis::frequency_files(freq_dir(task)).json;
    if (fs::exists(hfc_file)) {
      const nlohmann::json parsed = data::read_json_file(hfc_file, "delete its folder and rerun the study");  // outlives the loop
      for (const auto& s : parsed.at("spaces")) {
        hfc[s.at("space").get<std::string>()] = s.at("hfc").get<double>();
      }
      t.heatmap = fs::relative(analysis::frequency_files(freq_dir(task)).heatmap, o_.out).string();
    }
    for (const Cell& c : cells_of(task)) {
      const std::string& space = c.space;
      analysis::CellResult cell;
      cell.space = space;
      cell.camera = c.camera;
      cell.dim = spaces::by_name(space).dim;
      cell.hfc = hfc.count(space) ? hfc[space] : NAN;
      for (int epoch : c_.eval_epochs(task)) {
        const fs::path file = summary(c, epoch);
        ++evals_total;
        if (!fs::exists(file)) continue;
        ++evals_done;
        cell.evals.push_back(eval_point(file));
        const fs::path videos = file.parent_path() / "videos";
        if (fs::is_directory(videos)) {
          std::vector<fs::path> files;
          for (const auto& f : fs::directory_iterator(videos)) files.push_back(f.path());
          std::sort(files.begin(), files.end());
          if (!files.empty()) cell.video = fs::relative(files.front(), o_.out).string();
        }
      }
      for (double hold : holds(c)) {
        const fs::path file = summary(c, t.epochs, {true, hold});
        if (fs::exists(file)) cell.held.push_back({hold, eval_point(file)});
      }
      if (fs::exists(policy_dir(c) / "policy.json")) {
        cell.policy = shown_path(policy_dir(c), o_.out);
        // Exported from a retrain that is another run: its own evaluation.
        const fs::path own = summary_in(retrain_dir(c), t.epochs);
        if (fs::exists(own)) cell.policy_eval = eval_point(own);
      }
      t.cells.push_back(cell);
    }
    if (ablation() && first_view_s_.count(task)) t.first_view_s = first_view_s_.at(task);
    r.tasks.push_back(t);
  }
  {
    const std::lock_guard lock(mutex_);
    for (const auto& [stage, seconds] : timings_.items()) r.timings.emplace_back(stage, seconds.get<double>());
  }
  r.config_yaml = read_text(o_.out / "study.yaml");
  r.config_json = to_json(c_);
  r.obs = policy::to_string(policy_.obs);
  r.rerun = "lookat study --config " + (o_.out / "study.yaml").string() + " --out " + o_.out.string();
  if (evals_done < evals_total) {
    r.status = "Partial report: " + std::to_string(evals_done) + " of " + std::to_string(evals_total) +
               " evaluations done; Table I lists the cells that reached their last epoch. The study is running, "
               "or `" + r.rerun + "` continues it.";
  }
  return r;
}

void Study::run_all() {
  for (const Dataset& d : datasets()) collect(d);
  for (const auto& task : c_.tasks) {
    if (!cells_of(task).empty()) frequency(task);
  }
  // Cells in parallel: each worker takes the next cell; libtorch threads are
  // shared out. After the cells come the tasks' exports, so that a worker whose
  // cells are done exports (and, in a clone, retrains) a finished task's best
  // beside the last cells; a task whose cells still run is exported after them.
  const std::vector<Cell>& cells = cells_;
  const size_t items = cells.size() + c_.tasks.size();
  const int threads = cell_threads();
  std::atomic<size_t> next{0};
  std::atomic<bool> failed{false}, interrupted{false};
  std::string error;
  std::vector<std::thread> pool;
  for (int w = 0; w < workers(); ++w) {
    pool.emplace_back([&] {
      for (size_t i; !failed && !interrupted && (i = next++) < items;) {
        try {
          if (i < cells.size()) {
            cell(cells[i], threads);
            continue;
          }
          for (const analysis::TaskResult& t : gather().tasks) {
            if (t.task == c_.tasks[i - cells.size()] && task_finished(t)) {
              export_best(t);
            }
          }
        } catch (const Interrupted&) {
          interrupted = true;
        } catch (const std::exception& e) {
          const std::lock_guard lock(mutex_);
          if (!failed.exchange(true)) error = e.what();
        }
      }
    });
  }
  for (auto& t : pool) t.join();
  if (failed) throw std::runtime_error(error);
  if (interrupted) throw Interrupted{};
  for (const analysis::TaskResult& t : gather().tasks) export_best(t);  // the rest
}

StudyResult Study::run() {
  prepare();
  if (o_.part == StudyPart::prepare) return result_;
  try {
    switch (o_.part) {
      case StudyPart::all:
      case StudyPart::prepare:
        run_all();
        break;
      case StudyPart::cell: {
        const Cell& c = cells_.at(static_cast<size_t>(o_.cell));
        for (const Dataset& d : datasets_of(c)) collect(d);
        frequency(c.task);
        const int threads = o_.threads > 0 ? o_.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
        cell(c, threads);
        break;
      }
      case StudyPart::report:
        // T of the ablation is read from the data, as a run of the whole study does.
        for (const Dataset& d : datasets()) {
          if (fs::exists(dataset(d.task, d.camera))) collect(d);
        }
        for (const analysis::TaskResult& t : gather().tasks) {
          if (task_finished(t)) export_best(t);
        }
        break;
    }
  } catch (const Interrupted&) {
    result_.interrupted = true;
  }
  const analysis::StudyReport report = write_report();
  result_.report = o_.out / "REPORT.md";
  result_.table = analysis::table_one_text(report);
  return result_;
}

}  // namespace

StudyResult run_study(const StudyOptions& options, const std::function<void(const StudyEvent&)>& on_event,
                      const std::function<bool()>& stop) {
  return Study(options, on_event, stop).run();
}

}  // namespace lookat::study
