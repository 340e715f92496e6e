#include "cli/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace lookat::cli {

RecentRate::RecentRate(double min_window_s) : min_window_s_(min_window_s), samples_{{0.0, 0.0}} {}

double RecentRate::window(double t_s) const { return std::max(min_window_s_, t_s / 4); }

void RecentRate::add(double t_s, double net) {
  const auto& [t_last, net_last] = samples_.back();
  if (net == net_last || t_s - t_last < 1.0) return;
  samples_.emplace_back(t_s, net);
  // The window's start only moves forward (t - max(w, t/4) never falls), so
  // samples before the latest one at or before it are never needed again.
  const double start = t_s - window(t_s);
  while (samples_.size() > 1 && samples_[1].first <= start) samples_.pop_front();
}

double RecentRate::rate(double t_s, double net) const {
  const double start = t_s - window(t_s);
  auto reference = samples_.front();
  for (const auto& sample : samples_) {
    if (sample.first > start) break;
    reference = sample;
  }
  const double span = t_s - reference.first;
  return span >= 1.0 ? (net - reference.second) / span : NAN;
}

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long s = std::lround(seconds);
  char text[32];
  if (s >= 3600) {
    std::snprintf(text, sizeof text, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  } else {
    std::snprintf(text, sizeof text, "%ld:%02ld", s / 60, s % 60);
  }
  return text;
}

Progress::Progress(std::string what, long total, long already, bool percent)
    : what_(std::move(what)),
      total_(total),
      already_(already),
      percent_(percent),
      terminal_(::isatty(STDERR_FILENO)),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_ - std::chrono::hours(1)) {}

void Progress::update(long done, const std::string& note) {
  const auto now = std::chrono::steady_clock::now();
  recent_.add(std::chrono::duration<double>(now - start_).count(), done - already_);
  const auto interval = terminal_ ? std::chrono::milliseconds(100) : std::chrono::milliseconds(5000);
  if (now - last_draw_ < interval) return;
  last_draw_ = now;
  draw(done, note, false);
}

void Progress::finish(long done, const std::string& note) {
  recent_.add(std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(), done - already_);
  draw(done, note, true);
}

void Progress::draw(long done, const std::string& note, bool final) {
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  // A rate from less than a second of work says nothing yet (the first draw
  // comes at the first update): "?" until then. A finished job reports its
  // mean rate, a running one its recent rate (RecentRate).
  const double rate = final ? (elapsed > 0 ? (done - already_) / elapsed : NAN) : recent_.rate(elapsed, done - already_);
  const double eta = rate > 0 ? (total_ - done) / rate : NAN;
  constexpr int kWidth = 24;
  const int filled = total_ > 0 ? static_cast<int>(kWidth * std::min(1.0, static_cast<double>(done) / total_)) : 0;
  std::string bar(filled, '#');
  bar += std::string(kWidth - filled, '.');
  char count[64];
  if (percent_) {
    std::snprintf(count, sizeof count, "%5.1f %%", total_ > 0 ? 100.0 * done / total_ : 0.0);
  } else {
    if (std::isfinite(rate)) {
      std::snprintf(count, sizeof count, "%ld/%ld  %.2f/s", done, total_, rate);
    } else {
      std::snprintf(count, sizeof count, "%ld/%ld  ?/s", done, total_);
    }
  }
  std::fprintf(stderr, "%s%s [%s] %s  %s %s  %s%s", terminal_ ? "\r\033[K" : "", what_.c_str(), bar.c_str(), count,
               final ? "took" : "ETA", format_duration(final ? elapsed : eta).c_str(), note.c_str(),
               (final || !terminal_) ? "\n" : "");
  std::fflush(stderr);
}

}  // namespace lookat::cli
