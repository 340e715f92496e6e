// Child processes of a study: start, watch, interrupt and reap (child_process.h).
#include "study/child_process.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <stdexcept>
#include <thread>

namespace lookat::study {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
namespace {

int exit_status(int status) { return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status); }

pid_t start_child(const fs::path& program, const ChildSpec& spec) {
  std::vector<std::string> argv_text{program.string()};
  argv_text.insert(argv_text.end(), spec.args.begin(), spec.args.end());
  std::vector<char*> argv;
  for (auto& a : argv_text) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<std::string> env_text;
  for (char** e = environ; *e; ++e) env_text.emplace_back(*e);
  if (spec.passive && !std::getenv("OMP_WAIT_POLICY")) env_text.emplace_back("OMP_WAIT_POLICY=PASSIVE");
  env_text.insert(env_text.end(), spec.environment.begin(), spec.environment.end());  // later entries win
  std::vector<char*> envp;
  for (auto& e : env_text) envp.push_back(e.data());
  envp.push_back(nullptr);
  int log_fd = -1;
  if (!spec.log.empty()) {
    log_fd = ::open(spec.log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (log_fd < 0) throw std::runtime_error("cannot write the log " + spec.log.string());
    std::string header = "$";
    for (const auto& a : argv_text) header += " " + a;
    header += "\n";
    if (::write(log_fd, header.data(), header.size()) < 0) { /* the log is a courtesy */ }
  }
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    if (log_fd >= 0) ::close(log_fd);
    throw std::runtime_error("cannot start " + program.string() + ": fork failed");
  }
  if (pid == 0) {  // child: only async-signal-safe calls until exec
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);  // never outlive a killed parent
    if (::getppid() != parent) ::_exit(kInterrupted);
    // Its own process group: a Ctrl-C at the terminal reaches only the parent,
    // which forwards it once (a second SIGINT would kill the child at once).
    ::setpgid(0, 0);
    if (log_fd >= 0) {
      ::dup2(log_fd, STDOUT_FILENO);
      ::dup2(log_fd, STDERR_FILENO);
    }
    ::execve(argv[0], argv.data(), envp.data());
    ::_exit(127);
  }
  if (log_fd >= 0) ::close(log_fd);
  return pid;
}

}  // namespace

std::vector<int> run_children(const fs::path& program, const std::vector<ChildSpec>& children,
                              const std::function<bool()>& stop, const std::function<void()>& poll) {
  std::vector<pid_t> pids;
  for (const ChildSpec& spec : children) pids.push_back(start_child(program, spec));
  std::vector<int> statuses(pids.size(), -1);
  size_t running = pids.size();
  bool stopped = false, failed = false;
  const auto signal_running = [&](int signal) {
    for (size_t i = 0; i < pids.size(); ++i) {
      if (statuses[i] < 0) ::kill(pids[i], signal);
    }
  };
  auto last_poll = Clock::now();
  while (running > 0) {
    for (size_t i = 0; i < pids.size(); ++i) {
      if (statuses[i] >= 0) continue;
      int status = 0;
      const pid_t done = ::waitpid(pids[i], &status, WNOHANG);
      if (done < 0 && errno != EINTR) throw std::runtime_error("lost the child process " + program.string());
      if (done != pids[i]) continue;
      statuses[i] = exit_status(status);
      --running;
      if (statuses[i] != 0 && statuses[i] != kInterrupted && !failed) {
        failed = true;
        signal_running(SIGTERM);
      }
    }
    if (!stopped && running > 0 && stop()) {
      signal_running(SIGINT);
      stopped = true;
    }
    if (Clock::now() - last_poll > std::chrono::seconds(1)) {
      poll();
      last_poll = Clock::now();
    }
    if (running > 0) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return statuses;
}

int run_child(const fs::path& program, const std::vector<std::string>& args, const fs::path& log, bool passive,
              const std::function<bool()>& stop, const std::function<void()>& poll) {
  return run_children(program, {ChildSpec{args, {}, log, passive}}, stop, poll).front();
}

fs::path freeze_program(const fs::path& program, const fs::path& copy) {
  fs::create_directories(copy.parent_path());
  const fs::path partial = copy.string() + ".partial";
  std::error_code error;
  fs::copy_file(program, partial, fs::copy_options::overwrite_existing, error);
  if (!error) fs::rename(partial, copy, error);
  if (error) {
    fs::remove(partial);
    throw std::runtime_error("cannot copy " + program.string() + " to " + copy.string() + ": " + error.message());
  }
  return copy;
}

}  // namespace lookat::study
