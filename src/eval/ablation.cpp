#include "eval/ablation.h"

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

namespace lookat::eval {

Viewpoint parse_viewpoint(const std::string& text) {
  if (text == "follow") return {};
  if (text == "expert") return {ViewpointMode::expert, 0};
  const std::string prefix = "hold-after:";
  if (text.rfind(prefix, 0) == 0) {
    const std::string number = text.substr(prefix.size());
    char* end = nullptr;
    const double seconds = std::strtod(number.c_str(), &end);
    if (!number.empty() && end == number.c_str() + number.size() && std::isfinite(seconds) && seconds >= 0 &&
        seconds <= 3600) {
      return {ViewpointMode::hold, seconds};
    }
  }
  throw std::invalid_argument("--viewpoint must be follow, expert or hold-after:T with T in seconds (0 to 3600, e.g. "
                              "hold-after:2.5), got '" + text + "'");
}

std::string to_string(const Viewpoint& v) {
  switch (v.mode) {
    case ViewpointMode::follow: return "follow";
    case ViewpointMode::expert: return "expert";
    case ViewpointMode::hold: break;
  }
  std::ostringstream text;
  text << "hold-after:" << v.hold_after_s;
  return text.str();
}

ImageContent parse_image_content(const std::string& text) {
  if (text == "seen") return ImageContent::seen;
  if (text == "black") return ImageContent::black;
  if (text == "other-rollout") return ImageContent::other_rollout;
  throw std::invalid_argument("--image must be seen, black or other-rollout, got '" + text + "'");
}

std::string to_string(ImageContent image) {
  switch (image) {
    case ImageContent::seen: return "seen";
    case ImageContent::black: return "black";
    case ImageContent::other_rollout: return "other-rollout";
  }
  return "seen";
}

std::string eval_folder_name(const std::string& checkpoint_name, const Ablation& a) {
  std::ostringstream text;
  text << checkpoint_name;
  if (a.viewpoint.mode == ViewpointMode::hold) text << "-hold-after-" << a.viewpoint.hold_after_s << "s";
  if (a.viewpoint.mode == ViewpointMode::expert) text << "-expert-viewpoint";
  if (a.image == ImageContent::black) text << "-black-image";
  if (a.image == ImageContent::other_rollout) text << "-other-image";
  return text.str();
}

double hold_after_of_folder_name(const std::string& name) {
  const std::string marker = "-hold-after-";
  const size_t at = name.find(marker);
  if (at == std::string::npos || name.back() != 's') return 0;
  const std::string seconds = name.substr(at + marker.size(), name.size() - at - marker.size() - 1);
  char* end = nullptr;
  const double t = std::strtod(seconds.c_str(), &end);
  return !seconds.empty() && end == seconds.c_str() + seconds.size() && std::isfinite(t) && t > 0 ? t : 0;
}

}  // namespace lookat::eval
