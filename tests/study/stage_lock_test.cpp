#include "study/stage_lock.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>

#include "support/temp_dir.h"

namespace lookat::study {
namespace {

namespace fs = std::filesystem;

std::string host_of_this_machine() {
  const std::string me = StageLock::this_holder();
  return me.substr(0, me.find(' '));
}

TEST(StageLock, OneHolderAtATimeNamedAndReleased) {
  testing::TempDir dir;
  const fs::path file = dir / "locks" / "cell_x.lock";
  auto first = StageLock::try_acquire(file);
  ASSERT_TRUE(first);
  std::string holder;
  EXPECT_FALSE(StageLock::try_acquire(file, &holder));
  EXPECT_EQ(holder, StageLock::this_holder());  // "host pid"
  first.reset();
  EXPECT_FALSE(fs::exists(file));
  EXPECT_TRUE(StageLock::try_acquire(file));
  // Nothing but the lock is left behind by the attempts.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir / "locks"), fs::directory_iterator()), 0);
}

TEST(StageLock, AStaleLockIsTakenOverAndALiveOneWaitedFor) {
  testing::TempDir dir;
  const fs::path file = dir / "stage.lock";
  // A holder on this host whose process has ended.
  const pid_t gone = ::fork();
  if (gone == 0) ::_exit(0);
  ::waitpid(gone, nullptr, 0);
  std::ofstream(file) << host_of_this_machine() << " " << gone << "\n";
  EXPECT_TRUE(StageLock::try_acquire(file));

  // A holder on another host, fresh: kept; untouched for longer than kStaleAfter: taken.
  std::ofstream(file) << "elsewhere 12345\n";
  std::string holder;
  EXPECT_FALSE(StageLock::try_acquire(file, &holder));
  EXPECT_EQ(holder, "elsewhere 12345");
  fs::last_write_time(file, fs::file_time_type::clock::now() - StageLock::kStaleAfter - std::chrono::seconds(5));
  EXPECT_TRUE(StageLock::try_acquire(file));

  // acquire() waits while a live holder keeps it, and gives up on a stop.
  std::ofstream(file) << "elsewhere 12345\n";
  int polls = 0;
  std::string seen;
  EXPECT_FALSE(StageLock::acquire(file, [&] { return ++polls > 2; }, [&](const std::string& h) { seen = h; }));
  EXPECT_EQ(seen, "elsewhere 12345");
}

TEST(StageLock, AHeldLockStaysFresh) {
  testing::TempDir dir;
  const fs::path file = dir / "stage.lock";
  auto lock = StageLock::try_acquire(file);
  ASSERT_TRUE(lock);
  fs::last_write_time(file, fs::file_time_type::clock::now() - std::chrono::hours(1));
  std::this_thread::sleep_for(StageLock::kTouchEvery + std::chrono::seconds(1));
  EXPECT_LT(fs::file_time_type::clock::now() - fs::last_write_time(file), StageLock::kStaleAfter);
}

}  // namespace
}  // namespace lookat::study
