#include "cli/interrupt.h"

#include <time.h>

#include <atomic>
#include <csignal>

namespace lookat::cli {
namespace {

std::atomic<int> first_signal{0};
std::atomic<long> first_ms{0};

long now_ms() {  // clock_gettime is async-signal-safe
  timespec t{};
  ::clock_gettime(CLOCK_MONOTONIC, &t);
  return t.tv_sec * 1000L + t.tv_nsec / 1000000L;
}

extern "C" void on_signal(int signal) {
  int none = 0;
  if (first_signal.compare_exchange_strong(none, signal)) {
    first_ms = now_ms();
    return;
  }
  if (now_ms() - first_ms.load() > 1000) {
    std::signal(signal, SIG_DFL);
    std::raise(signal);
  }
}

}  // namespace

void install_interrupt_handler() {
  for (int s : {SIGINT, SIGTERM, SIGUSR1}) std::signal(s, on_signal);
}

bool interrupt_requested() { return first_signal.load() != 0; }

int interrupt_signal() { return first_signal.load(); }

}  // namespace lookat::cli
