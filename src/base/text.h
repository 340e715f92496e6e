// Joining names for messages and reports ("a, b, c").
#pragma once

#include <string>
#include <string_view>

namespace lookat::base {

/// \brief The parts, in order, with the separator between them; "" for none.
template <class Range>
std::string join(const Range& parts, std::string_view separator) {
  std::string out;
  bool first = true;
  for (const auto& part : parts) {
    if (!first) out += separator;
    out += std::string_view(part);
    first = false;
  }
  return out;
}

}  // namespace lookat::base
