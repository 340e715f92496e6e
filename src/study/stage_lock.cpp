// A stage's lock in a study folder that several runners share (stage_lock.h).
#include "study/stage_lock.h"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <fstream>
#include <sstream>

namespace lookat::study {
namespace fs = std::filesystem;

namespace {

std::string host_name() {
  char name[256] = {};
  ::gethostname(name, sizeof name - 1);
  return name;
}

// Whether the lock's holder has gone: its process has ended (on this host), or
// it has not touched the lock for kStaleAfter (any host, or a reused pid).
bool stale(const fs::path& file, const std::string& holder) {
  std::error_code error;
  const auto touched = fs::last_write_time(file, error);
  if (error) return false;  // gone already: the next attempt takes it
  if (fs::file_time_type::clock::now() - touched > StageLock::kStaleAfter) return true;
  std::istringstream in(holder);
  std::string host;
  long pid = 0;
  if (!(in >> host >> pid)) return false;  // being written: give it time
  return host == host_name() && pid > 0 && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH;
}

std::string read_holder(const fs::path& file) {
  std::ifstream in(file);
  std::string text;
  std::getline(in, text);
  return text;
}

}  // namespace

std::string StageLock::this_holder() { return host_name() + " " + std::to_string(::getpid()); }

StageLock::StageLock(fs::path file) : file_(std::move(file)) {
  toucher_ = std::thread([this] {
    auto last = std::chrono::steady_clock::now();
    while (!released_) {
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
      if (std::chrono::steady_clock::now() - last < kTouchEvery) continue;
      std::error_code error;
      fs::last_write_time(file_, fs::file_time_type::clock::now(), error);
      last = std::chrono::steady_clock::now();
    }
  });
}

StageLock::~StageLock() {
  released_ = true;
  toucher_.join();
  std::error_code error;
  fs::remove(file_, error);
}

std::unique_ptr<StageLock> StageLock::try_acquire(const fs::path& file, std::string* holder) {
  fs::create_directories(file.parent_path());
  const std::string me = this_holder();
  // A file of our own, then a hard link to the lock's name: link() is atomic
  // on every filesystem a cluster shares, where O_EXCL may not be.
  const fs::path mine = file.string() + "." + host_name() + "." + std::to_string(::getpid());
  for (int attempt = 0; attempt < 2; ++attempt) {
    {
      std::ofstream out(mine, std::ios::trunc);
      out << me << "\n";
    }
    const bool linked = ::link(mine.c_str(), file.c_str()) == 0;
    std::error_code error;
    fs::remove(mine, error);
    if (linked) return std::unique_ptr<StageLock>(new StageLock(file));
    const std::string other = read_holder(file);
    if (holder) *holder = other;
    if (attempt > 0 || !stale(file, other)) return nullptr;
    // Stale: one taker renames it away (atomic: only one succeeds), then all retry.
    const fs::path away = file.string() + ".stale." + host_name() + "." + std::to_string(::getpid());
    fs::rename(file, away, error);
    fs::remove(away, error);
  }
  return nullptr;
}

std::unique_ptr<StageLock> StageLock::acquire(const fs::path& file, const std::function<bool()>& stop,
                                              const std::function<void(const std::string&)>& waiting) {
  for (;;) {
    std::string holder;
    if (auto lock = try_acquire(file, &holder)) return lock;
    if (stop()) return nullptr;
    waiting(holder);
    std::this_thread::sleep_for(std::chrono::seconds(1));
  }
}

}  // namespace lookat::study
