// A progress line for long jobs on stderr: done/total, rate, ETA and a note.
// Redrawn in place on a terminal (at most 10 times a second), one line every
// few seconds otherwise (logs, CI).
#pragma once

#include <chrono>
#include <string>

namespace lookat::cli {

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
};

/// "1:05", "12:00:03"
std::string format_duration(double seconds);

}  // namespace lookat::cli
