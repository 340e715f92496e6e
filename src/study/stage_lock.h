// A stage's lock in a study folder that several runners share (the array
// tasks of a Slurm job on a shared filesystem, or two studies started on one
// folder): it names its holder, is taken atomically even on NFS (a hard link
// to a file of one's own), stays fresh while held (touched every few seconds)
// and is taken over when stale: its holder's process is gone (same host) or
// it has not been touched for kStaleAfter.
#pragma once

#include <atomic>
#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <thread>

namespace lookat::study {

class StageLock {
 public:
  static constexpr auto kTouchEvery = std::chrono::seconds(10);
  static constexpr auto kStaleAfter = std::chrono::seconds(120);

  /// \brief Takes the lock at `file`, waiting while another live runner holds
  /// it (`waiting` is told who, once a second). Returns null when `stop` asks
  /// to stop first.
  static std::unique_ptr<StageLock> acquire(const std::filesystem::path& file, const std::function<bool()>& stop,
                                            const std::function<void(const std::string& holder)>& waiting);
  /// \brief Takes the lock if free or stale, else returns null at once.
  static std::unique_ptr<StageLock> try_acquire(const std::filesystem::path& file, std::string* holder = nullptr);

  ~StageLock();  ///< releases it
  StageLock(const StageLock&) = delete;
  StageLock& operator=(const StageLock&) = delete;

  /// "host pid": who holds a lock, as its file says.
  static std::string this_holder();

 private:
  explicit StageLock(std::filesystem::path file);
  std::filesystem::path file_;
  std::atomic<bool> released_{false};
  std::thread toucher_;
};

}  // namespace lookat::study
