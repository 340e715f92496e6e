// Numbers as the reports and the windows' overlays print them.
#pragma once

#include <cmath>
#include <cstdio>
#include <string>

namespace lookat::base {

/// \brief value with exactly digits decimals ("0.84"), or "n/a" when it is
/// not finite (a measure that had nothing to measure).
inline std::string fixed(double value, int digits) {
  if (!std::isfinite(value)) return "n/a";
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", digits, value);
  return text;
}

}  // namespace lookat::base
