#include "base/test_seam.h"

#include <signal.h>

#include <atomic>
#include <cstdlib>
#include <string>

namespace lookat::base::test_seam {
namespace {

struct Target {
  std::string phase;
  long count = 0;
};

Target target_from_environment() {
  const char* value = std::getenv("LOOKAT_TEST_KILL_AT");
  if (!value) return {};
  const std::string text(value);
  const size_t colon = text.find(':');
  Target t{text.substr(0, colon), 1};
  if (colon != std::string::npos) t.count = std::strtol(text.c_str() + colon + 1, nullptr, 10);
  return t;
}

}  // namespace

void kill_point(const char* phase) {
  static const Target target = target_from_environment();
  static std::atomic<long> passes{0};
  if (target.phase.empty() || target.phase != phase) return;
  if (++passes >= target.count) ::raise(SIGKILL);
}

}  // namespace lookat::base::test_seam
