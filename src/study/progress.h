// A study's progress: stages done and reused, the work done against the work
// planned (weighed by the cost model), the events the front end shows, and
// the wall time of each stage in timings.json, merged with what other
// runners of the same study wrote. Safe to use from the study's workers.
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "study/study.h"

namespace lookat::study {

class StudyProgress {
 public:
  /// What the study plans in all: stages and work (called at each event;
  /// both can grow once the datasets exist).
  struct Totals {
    int stages = 0;
    double work = 0;
  };
  /// timings_file: timings.json; lock_file: the lock runners of one study
  /// take to merge it.
  StudyProgress(std::filesystem::path timings_file, std::filesystem::path lock_file,
                std::function<void(const StudyEvent&)> on_event, std::function<Totals()> totals);

  /// \brief Reads the timings an earlier run of the study recorded.
  void load_timings();
  /// \brief From now on, each computed stage is also recorded in `file`
  /// (stages.json) as stage -> `stamp` (what made it: the binary's identity).
  void stamp_stages(std::filesystem::path file, nlohmann::ordered_json stamp);
  /// \brief Tells the front end; with `running_stage`, also the work that
  /// stage has done so far (cells in parallel each count theirs).
  void event(const std::string& message, const std::string& running_stage = "", double running_work = 0);
  /// \brief A stage is done: computed now (its wall time is recorded) or
  /// found done on disk (reused); `cost` in the cost model's units.
  void finished(const std::string& stage, double seconds, bool reused, double cost);
  /// \brief Work a resumed child had done before this run: done, but reused.
  void add_reused_work(double work);
  /// \brief Work found to be needed on the way (a retrain).
  void add_planned_work(double work);

  int stages_run() const;
  int stages_reused() const;
  /// \brief Stage and seconds, in the order the stages first ran.
  std::vector<std::pair<std::string, double>> timings() const;

 private:
  void record_timing(const std::string& stage, double seconds);  // callers hold mutex_

  std::filesystem::path timings_file_, lock_file_, stamps_file_;
  nlohmann::ordered_json stamp_;
  std::function<void(const StudyEvent&)> on_event_;
  std::function<Totals()> totals_;
  mutable std::mutex mutex_;
  int done_ = 0, run_ = 0, reused_ = 0;
  double work_done_ = 0, work_reused_ = 0, extra_work_ = 0;
  std::map<std::string, double> running_;  // stage -> work its child has done so far
  nlohmann::ordered_json timings_ = nlohmann::ordered_json::object();
};

}  // namespace lookat::study
