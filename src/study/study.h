// The comparative study as one resumable job (paper §V): for each task,
// collect (or reuse) the demonstrations and analyse their spectra; for each
// task and space (a cell), train a policy and evaluate it every eval_every
// epochs; then write REPORT.md with Table I, the success curves and the
// frequency heatmaps.
//
// Training and evaluation run as child processes of the lookat program (each
// with its own log), so cells can run side by side without sharing libtorch's
// global state, and a crash or kill of one loses nothing of the others.
// Everything a stage finishes stays on disk under its final name; a stage whose
// output exists is never run again, and an interrupted one is resumed.
//
//   <out>/study.yaml                   the resolved configuration (fixed at the first run)
//   <out>/data/<task>.h5               demonstrations
//   <out>/freq/<task>/                 spectrum.csv, hfc.json, heatmap.png
//   <out>/runs/<task>_<space>/         training run; eval/<epoch>/summary.json
//   <out>/logs/                        one log per child process
//   <out>/locks/                       a lock per stage while it runs (study/stage_lock.h)
//   <out>/timings.json                 wall time of every finished stage
//   <out>/success_<task>.png           success versus epochs (Fig. 3)
//   <out>/REPORT.md                    rewritten after every evaluation (marked partial until the end)
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "robot/robot_model.h"
#include "study/config.h"

namespace lookat::study {

/// What of a study one invocation does: all of it, or the parts a cluster's
/// jobs share out (study/slurm.h).
enum class StudyPart {
  all,      ///< every stage, cells side by side in `workers`
  prepare,  ///< check and fix the configuration, freeze the binary; no stage
  cell,     ///< one cell: its datasets and spectra if missing, its training and evaluations
  report,   ///< the report of what is finished, and the best policies of finished tasks
  report_only,  ///< the report of what is finished (REPORT.md, summary.json, report/); nothing else runs
};

struct StudyOptions {
  std::filesystem::path out;
  StudyConfig config;
  const robot::RobotModel* model = nullptr;  ///< required: the robot of every cell (the children run the default one)
  std::filesystem::path program = "/proc/self/exe";  ///< the lookat binary the children run
  bool force = false;  ///< start again over an existing study with another configuration
  /// Go on with another binary, or on a CPU with other features, than the
  /// study's frozen one (study/binary.h); the report marks the stages it makes.
  bool allow_binary_change = false;
  StudyPart part = StudyPart::all;
  int cell = -1;       ///< with StudyPart::cell: its index in the config's cell list
  int threads = 0;     ///< with StudyPart::cell: libtorch threads (0: every core)
};

struct StudyEvent {
  int stages_done = 0, stages_total = 0;
  int stages_reused = 0;  ///< of those done, found finished on disk
  /// The work, weighed by a rough cost per stage (training epochs and rollouts),
  /// for progress and its ETA: done so far (running stages included), found
  /// done on disk, and in all.
  double work_done = 0, work_reused = 0, work_total = 0;
  std::string stage;   ///< what runs now, e.g. "pick_place L_E train 12/30 epochs"
};

struct StudyResult {
  bool interrupted = false;
  int stages_run = 0;       ///< stages computed by this invocation
  int stages_reused = 0;    ///< stages found finished on disk
  std::filesystem::path report;
  std::string table;        ///< Table I as plain text, for the terminal
  std::vector<std::string> warnings;  ///< what the study could not do as planned, and why (a policy retrained as another run)
};

/// \brief Runs (or resumes) the study. `stop` is polled; on a stop the running
/// children are interrupted (they keep their finished epochs and rollouts) and
/// the result says interrupted. Throws std::runtime_error naming a failed
/// stage and its log.
StudyResult run_study(const StudyOptions& options, const std::function<void(const StudyEvent&)>& on_event,
                      const std::function<bool()>& stop);

}  // namespace lookat::study
