// A progress line for long jobs on stderr: done/total, rate, ETA and a note.
// Redrawn in place on a terminal (at most 10 times a second), one line every
// few seconds otherwise (logs, CI).
#pragma once

#include <chrono>
#include <deque>
#include <string>
#include <utility>

namespace lookat::cli {

/// The rate of a job's recent work: what it did over the last quarter of its
/// running time (at least min_window_s), so that its ETA forgets a slow start
/// (a stage run beside a build, a cold cache) within a fraction of the run
/// instead of carrying it to the end, as the rate since the start does.
class RecentRate {
 public:
  explicit RecentRate(double min_window_s = 600);
  /// \param t_s seconds since the job started; \param net work done in this run by then
  void add(double t_s, double net);
  /// Work per second over the window that ends at t_s; NaN over less than a second.
  double rate(double t_s, double net) const;

 private:
  double window(double t_s) const;
  double min_window_s_;
  // (t, net) where the work changed, at most one a second, oldest first; the
  // front is the latest sample at or before the window's start (the job's start at first).
  std::deque<std::pair<double, double>> samples_;
};

class Progress {
 public:
  /// \param already items done before this run (a resume): not counted in the rate
  /// \param percent show done/total as a percentage (for work in arbitrary units)
  Progress(std::string what, long total, long already = 0, bool percent = false);
  void update(long done, const std::string& note = "");
  /// Items found done during the run (a resumed part): not counted in the rate either.
  void set_already(long already) { already_ = already; }
  void finish(long done, const std::string& note = "");
  long total() const { return total_; }

 private:
  void draw(long done, const std::string& note, bool final);
  std::string what_;
  long total_, already_;
  bool percent_;
  bool terminal_;
  std::chrono::steady_clock::time_point start_, last_draw_;
  RecentRate recent_;
};

/// "1:05", "12:00:03"
std::string format_duration(double seconds);

}  // namespace lookat::cli
