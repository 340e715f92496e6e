#include "eval/viewpoint.h"

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

namespace lookat::eval {

Viewpoint parse_viewpoint(const std::string& text) {
  if (text == "follow") return {};
  const std::string prefix = "hold-after:";
  if (text.rfind(prefix, 0) == 0) {
    const std::string number = text.substr(prefix.size());
    char* end = nullptr;
    const double seconds = std::strtod(number.c_str(), &end);
    if (!number.empty() && end == number.c_str() + number.size() && std::isfinite(seconds) && seconds >= 0 &&
        seconds <= 3600) {
      return {true, seconds};
    }
  }
  throw std::invalid_argument("--viewpoint must be follow or hold-after:T with T in seconds (0 to 3600, e.g. "
                              "hold-after:2.5), got '" + text + "'");
}

std::string to_string(const Viewpoint& v) {
  if (!v.hold) return "follow";
  std::ostringstream text;
  text << "hold-after:" << v.hold_after_s;
  return text.str();
}

std::string eval_folder_name(const std::string& checkpoint_name, const Viewpoint& v) {
  if (!v.hold) return checkpoint_name;
  std::ostringstream text;
  text << checkpoint_name << "-hold-after-" << v.hold_after_s << "s";
  return text.str();
}

}  // namespace lookat::eval
