// A study on a Slurm cluster: one array task per cell, each running
// `lookat study --cell I` on the shared study folder, and a report job after
// them all. The scripts land in <out>/slurm/ (docs/study.md "The study on a Slurm
// cluster"); stages share out through their locks (study/stage_lock.h).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "study/study.h"

namespace lookat::study {

struct SlurmOptions {
  std::string partition;     ///< empty: the cluster's default
  std::string time_limit;    ///< per array task, as sbatch --time takes it; empty: the partition's
  int max_parallel = 0;      ///< array tasks at once (sbatch --array=0-N%K); 0: no limit
  int gpus_per_cell = 0;
  int cpus_per_cell = 2;
  bool dry_run = false;      ///< write the scripts, submit nothing
};

struct SlurmSubmission {
  std::filesystem::path cells_script, report_script;
  int cells = 0;
  std::string cells_job, report_job;  ///< empty with dry_run
};

/// \brief Prepares the study (configuration, frozen binary), writes its
/// scripts and, unless dry_run, submits them with sbatch. Throws naming the
/// problem (a bad option, sbatch missing or refusing).
SlurmSubmission submit_to_slurm(const StudyOptions& study, const SlurmOptions& slurm);

/// \brief After a stop asked by Slurm (USR1 before the time limit, SIGTERM at
/// a preemption): puts this array task back in the queue, since a cluster
/// cannot be assumed to requeue on an exit code. Returns what it did, or an
/// empty string outside an array task.
std::string requeue_this_array_task();

/// \brief The CPUs Slurm gave this task (SLURM_CPUS_PER_TASK), 0 outside
/// Slurm. Throws naming the variable when it is not a count in [1, 4096].
int slurm_cpus_per_task();

}  // namespace lookat::study
