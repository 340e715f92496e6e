// Child processes of a study: each stage's lookat command runs in its own
// process with its own log, so cells run side by side without sharing
// libtorch's global state, and a crash or kill of one loses nothing of the others.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace lookat::study {

/// The exit status of a lookat command stopped by Ctrl-C (it keeps what it finished).
constexpr int kInterrupted = 130;

/// \brief Runs program with args, its output appended to log; polls `poll`
/// about once a second and forwards a stop as SIGINT. Returns the exit status
/// (128 + signal when killed by one). With `passive`, idle OpenMP threads sleep
/// instead of spinning (unless the user chose): children side by side on few
/// cores otherwise slow each other down several times over. The child dies
/// with the study.
int run_child(const std::filesystem::path& program, const std::vector<std::string>& args,
              const std::filesystem::path& log, bool passive, const std::function<bool()>& stop,
              const std::function<void()>& poll);

struct ChildSpec {
  std::vector<std::string> args;
  std::vector<std::string> environment;  ///< NAME=value added to this process's environment
  std::filesystem::path log;             ///< empty: the child writes where this process does
  bool passive = false;                  ///< as run_child's
};

/// rief Runs several children of program side by side (the ranks of a
/// training) and returns their exit statuses in order. A stop is forwarded to
/// each as SIGINT; when one fails (neither 0 nor kInterrupted) the others get
/// SIGTERM, so none waits forever for a lost peer.
std::vector<int> run_children(const std::filesystem::path& program, const std::vector<ChildSpec>& children,
                              const std::function<bool()>& stop, const std::function<void()>& poll);

/// \brief Copies the running program to `copy` (atomically), so that a long
/// study's children keep running the binary it started with while the build
/// tree changes. Returns `copy`.
std::filesystem::path freeze_program(const std::filesystem::path& program, const std::filesystem::path& copy);

}  // namespace lookat::study
