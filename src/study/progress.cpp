// A study's progress, its events and its timings.json (progress.h).
#include "study/progress.h"

#include <algorithm>

#include "base/atomic_file.h"
#include "base/json_file.h"
#include "base/test_seam.h"
#include "study/stage_lock.h"

namespace lookat::study {
namespace fs = std::filesystem;

namespace {
constexpr const char* kTimingsRemedy = "delete it to rerun the study's timings from here on";
}

StudyProgress::StudyProgress(fs::path timings_file, fs::path lock_file, std::function<void(const StudyEvent&)> on_event,
                             std::function<Totals()> totals)
    : timings_file_(std::move(timings_file)),
      lock_file_(std::move(lock_file)),
      on_event_(std::move(on_event)),
      totals_(std::move(totals)) {}

void StudyProgress::load_timings() {
  const std::lock_guard lock(mutex_);
  if (fs::exists(timings_file_)) timings_ = base::read_json_file<nlohmann::ordered_json>(timings_file_, kTimingsRemedy);
}

void StudyProgress::stamp_stages(fs::path file, nlohmann::ordered_json stamp) {
  const std::lock_guard lock(mutex_);
  stamps_file_ = std::move(file);
  stamp_ = std::move(stamp);
}

void StudyProgress::event(const std::string& message, const std::string& running_stage, double running_work) {
  const std::lock_guard lock(mutex_);
  if (!running_stage.empty()) running_[running_stage] = running_work;
  double running = 0;
  for (const auto& [stage, work] : running_) running += work;
  const Totals totals = totals_();
  StudyEvent e;
  e.stages_done = done_;
  e.stages_total = totals.stages;
  e.stages_reused = reused_;
  e.stage = message;
  e.work_total = totals.work + extra_work_;
  e.work_done = std::min(e.work_total, work_done_ + running);
  e.work_reused = work_reused_;
  on_event_(e);
}

void StudyProgress::finished(const std::string& stage, double seconds, bool reused, double cost) {
  {
    const std::lock_guard lock(mutex_);
    ++done_;
    running_.erase(stage);
    work_done_ += cost;
    if (reused) work_reused_ += cost;
    ++(reused ? reused_ : run_);
    if (!reused) record_timing(stage, seconds);
  }
  event(stage + (reused ? " (done before)" : " done"));
  if (!reused) base::test_seam::kill_point("study-stage");
}

void StudyProgress::add_reused_work(double work) {
  const std::lock_guard lock(mutex_);
  work_reused_ += work;
}

void StudyProgress::add_planned_work(double work) {
  const std::lock_guard lock(mutex_);
  extra_work_ += work;
}

int StudyProgress::stages_run() const {
  const std::lock_guard lock(mutex_);
  return run_;
}

int StudyProgress::stages_reused() const {
  const std::lock_guard lock(mutex_);
  return reused_;
}

std::vector<std::pair<std::string, double>> StudyProgress::timings() const {
  const std::lock_guard lock(mutex_);
  std::vector<std::pair<std::string, double>> out;
  for (const auto& [stage, seconds] : timings_.items()) out.emplace_back(stage, seconds.get<double>());
  return out;
}

// The file wins over what this runner read when it started: another runner
// may have run a stage again since (a cell trained anew in a clone).
void StudyProgress::record_timing(const std::string& stage, double seconds) {
  const auto lock = StageLock::acquire(lock_file_, [] { return false; }, [](const std::string&) {});
  if (fs::exists(timings_file_)) {
    auto merged = base::read_json_file<nlohmann::ordered_json>(timings_file_, kTimingsRemedy);
    for (const auto& [name, value] : timings_.items()) {
      if (!merged.contains(name)) merged[name] = value;
    }
    timings_ = std::move(merged);
  }
  timings_[stage] = seconds;
  base::write_file_atomically(timings_file_, timings_.dump(2) + "\n", true);
  if (!stamps_file_.empty()) {
    nlohmann::ordered_json stamps = nlohmann::ordered_json::object();
    if (fs::exists(stamps_file_)) stamps = base::read_json_file<nlohmann::ordered_json>(stamps_file_, kTimingsRemedy);
    stamps[stage] = stamp_;
    base::write_file_atomically(stamps_file_, stamps.dump(2) + "\n", true);
  }
}

}  // namespace lookat::study
