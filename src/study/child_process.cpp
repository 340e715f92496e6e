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

int run_child(const fs::path& program, const std::vector<std::string>& args, const fs::path& log, bool passive,
              const std::function<bool()>& stop, const std::function<void()>& poll) {
  std::vector<std::string> argv_text{program.string()};
  argv_text.insert(argv_text.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_text) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<std::string> env_text;
  for (char** e = environ; *e; ++e) env_text.emplace_back(*e);
  if (passive && !std::getenv("OMP_WAIT_POLICY")) env_text.emplace_back("OMP_WAIT_POLICY=PASSIVE");
  std::vector<char*> envp;
  for (auto& e : env_text) envp.push_back(e.data());
  envp.push_back(nullptr);
  const int log_fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (log_fd < 0) throw std::runtime_error("cannot write the log " + log.string());
  {
    std::string header = "$";
    for (const auto& a : argv_text) header += " " + a;
    header += "\n";
    if (::write(log_fd, header.data(), header.size()) < 0) { /* the log is a courtesy */ }
  }
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(log_fd);
    throw std::runtime_error("cannot start " + program.string() + ": fork failed");
  }
  if (pid == 0) {  // child: only async-signal-safe calls until exec
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);  // never outlive a killed study
    if (::getppid() != parent) ::_exit(kInterrupted);
    ::dup2(log_fd, STDOUT_FILENO);
    ::dup2(log_fd, STDERR_FILENO);
    ::execve(argv[0], argv.data(), envp.data());
    ::_exit(127);
  }
  ::close(log_fd);
  bool signalled = false;
  auto last_poll = Clock::now();
  int status = 0;
  for (;;) {
    const pid_t done = ::waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    if (done < 0 && errno != EINTR) throw std::runtime_error("lost the child process " + program.string());
    if (!signalled && stop()) {
      ::kill(pid, SIGINT);
      signalled = true;
    }
    if (Clock::now() - last_poll > std::chrono::seconds(1)) {
      poll();
      last_poll = Clock::now();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return 128 + WTERMSIG(status);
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
