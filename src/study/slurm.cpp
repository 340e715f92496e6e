// A study on a Slurm cluster: the array job's scripts and their submission (slurm.h).
#include "study/slurm.h"

#include <charconv>
#include <cstdio>
#include <cstring>
#include <cstdlib>
#include <regex>
#include <sstream>
#include <stdexcept>

#include "base/atomic_file.h"

namespace lookat::study {
namespace fs = std::filesystem;
namespace {

// Seconds of warning before the time limit: enough for a training to stop at
// its next step, write its checkpoint and requeue.
constexpr int kWarningSeconds = 120;

std::string quoted(const std::string& text) {  // for a bash script
  std::string out = "'";
  for (char ch : text) out += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return out + "'";
}

// Runs a command, returning its standard output; throws with its output when it fails.
std::string command_output(const std::string& command) {
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (!pipe) throw std::runtime_error("cannot run " + command);
  std::string out;
  char buffer[512];
  while (std::fgets(buffer, sizeof buffer, pipe)) out += buffer;
  const int status = ::pclose(pipe);
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  if (status != 0) throw std::runtime_error(command + " failed: " + out);
  return out;
}

void check(const SlurmOptions& s) {
  if (s.max_parallel < 0) throw std::invalid_argument("--max-parallel must be 0 (no limit) or more");
  if (s.cpus_per_cell < 1) throw std::invalid_argument("--cpus-per-cell must be at least 1");
  if (s.gpus_per_cell < 0) throw std::invalid_argument("--gpus-per-cell must be 0 or more");
  static const std::regex time_format(R"((\d+-)?\d+(:\d{2}){0,2})");
  if (!s.time_limit.empty() && !std::regex_match(s.time_limit, time_format)) {
    throw std::invalid_argument("--time " + s.time_limit + " is not a Slurm time (e.g. 04:00:00 or 1-12:00:00)");
  }
  static const std::regex name_format(R"([A-Za-z0-9_.,-]+)");
  if (!s.partition.empty() && !std::regex_match(s.partition, name_format)) {
    throw std::invalid_argument("--partition " + s.partition + " is not a partition name");
  }
}

std::string header(const std::string& name, const fs::path& log, const SlurmOptions& s) {
  std::ostringstream h;
  h << "#!/bin/bash\n"
    << "# Written by lookat study --slurm; submit again with the same command, or by hand\n"
    << "#SBATCH --job-name=" << name << "\n"
    << "#SBATCH --output=" << log.string() << "\n"
    << "#SBATCH --open-mode=append\n"
    << "#SBATCH --ntasks=1\n"
    << "#SBATCH --cpus-per-task=" << s.cpus_per_cell << "\n";
  if (!s.partition.empty()) h << "#SBATCH --partition=" << s.partition << "\n";
  return h.str();
}

}  // namespace

SlurmSubmission submit_to_slurm(const StudyOptions& study, const SlurmOptions& slurm) {
  if (study.config.seeds_best()) {
    throw std::invalid_argument(std::string("seeded_spaces: '") + kBestSpace + "' is known only once the first runs are "
                                "evaluated, and a cluster's array needs its cells when it is submitted; name the "
                                "spaces instead, or run the study locally");
  }
  check(slurm);
  StudyOptions prepare = study;
  prepare.part = StudyPart::prepare;
  run_study(prepare, [](const StudyEvent&) {}, [] { return false; });

  const fs::path out = fs::absolute(study.out);
  const fs::path dir = out / "slurm";
  fs::create_directories(dir / "logs");
  SlurmSubmission r;
  r.cells = static_cast<int>(study.config.cell_list().size());
  r.cells_script = dir / "cells.sbatch";
  r.report_script = dir / "report.sbatch";
  const std::string lookat = quoted((out / "bin" / "lookat").string());
  const std::string where = " --config " + quoted((out / "study.yaml").string()) + " --out " + quoted(out.string());
  const std::string name = "lookat-" + out.filename().string();

  std::ostringstream cells;
  cells << header(name, dir / "logs" / "cell_%a.log", slurm)
        << "#SBATCH --array=0-" << r.cells - 1 << (slurm.max_parallel > 0 ? "%" + std::to_string(slurm.max_parallel) : "")
        << "\n"
        << "#SBATCH --requeue\n"
        // Without B: the warning reaches the step's processes, lookat among them.
        << "#SBATCH --signal=USR1@" << kWarningSeconds << "\n";
  if (!slurm.time_limit.empty()) cells << "#SBATCH --time=" << slurm.time_limit << "\n";
  if (slurm.gpus_per_cell > 0) cells << "#SBATCH --gpus-per-task=" << slurm.gpus_per_cell << "\n";
  cells << "# One cell per array task: collects its task's data if no other task has, trains and evaluates.\n"
        << "# On USR1 (the time limit's warning) or SIGTERM (preemption) lookat keeps its work and requeues\n"
        << "# this task, which then resumes where it stopped.\n"
        << "echo \"== $(date -Is) array task $SLURM_ARRAY_TASK_ID on $(hostname), restart ${SLURM_RESTART_COUNT:-0}\"\n"
        << "exec srun --ntasks=1 " << lookat << " study" << where << " --cell \"$SLURM_ARRAY_TASK_ID\"\n";
  base::write_file_atomically(r.cells_script, cells.str(), /*force=*/true);

  std::ostringstream report;
  report << header(name + "-report", dir / "logs" / "report.log", slurm);
  if (!slurm.time_limit.empty()) report << "#SBATCH --time=00:30:00\n";
  report << "# Submitted to run after every array task succeeded; to rerun by hand:  bash " << r.report_script.string()
         << "\n"
         << "exec " << lookat << " study" << where << " --report\n";
  base::write_file_atomically(r.report_script, report.str(), /*force=*/true);
  fs::permissions(r.cells_script, fs::perms::owner_exec | fs::perms::group_exec, fs::perm_options::add);
  fs::permissions(r.report_script, fs::perms::owner_exec | fs::perms::group_exec, fs::perm_options::add);

  if (slurm.dry_run) return r;
  if (std::system("command -v sbatch >/dev/null 2>&1") != 0) {
    throw std::runtime_error("sbatch is not on PATH: run on a Slurm login node, or pass --dry-run to only write " +
                             dir.string());
  }
  const auto job_id = [](const std::string& parsable) { return parsable.substr(0, parsable.find(';')); };
  r.cells_job = job_id(command_output("sbatch --parsable " + quoted(r.cells_script.string())));
  r.report_job = job_id(
      command_output("sbatch --parsable --dependency=afterok:" + r.cells_job + " " + quoted(r.report_script.string())));
  base::write_file_atomically(dir / "jobs.txt", "cells " + r.cells_job + "\nreport " + r.report_job + "\n", true);
  return r;
}

int slurm_cpus_per_task() {
  const char* text = std::getenv("SLURM_CPUS_PER_TASK");
  if (!text) return 0;
  int value = 0;
  const char* end = text + std::strlen(text);
  const auto [stop, error] = std::from_chars(text, end, value);
  if (error != std::errc() || stop != end || value < 1 || value > 4096) {
    throw std::invalid_argument(std::string("the environment variable SLURM_CPUS_PER_TASK=") + text +
                                " must be a count of CPUs in [1, 4096]");
  }
  return value;
}

std::string requeue_this_array_task() {
  const char* array = std::getenv("SLURM_ARRAY_JOB_ID");
  const char* task = std::getenv("SLURM_ARRAY_TASK_ID");
  if (!array || !task) return "";
  // The array task's own id: SLURM_JOB_ID alone may name the whole array.
  const std::string id = std::string(array) + "_" + task;
  command_output("scontrol requeue " + id);
  return "requeued array task " + id + "; it resumes where this one stopped";
}

}  // namespace lookat::study
