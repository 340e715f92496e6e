// What the policy observes: the mode, below both observation and policy so
// that the policy's settings and the observation contract share one enum.
// Header only: the policy-only GPU build (LOOKAT_POLICY_ONLY) needs it too.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

namespace lookat::observation {

/// What the policy observes (docs/policy.md "Observation modes").
enum class ObsMode {
  image,       ///< ego RGB + robot state in the space: the paper's
  privileged,  ///< robot + object state, no image ("state" is its old name)
  visible,     ///< robot state + the task keypoints the ego camera sees (sim/visibility.h)
};

/// The names users type; the first name of a mode is the one written back.
inline constexpr std::pair<const char*, ObsMode> kObsModeNames[] = {
    {"image", ObsMode::image}, {"privileged", ObsMode::privileged}, {"visible", ObsMode::visible},
    {"state", ObsMode::privileged}};

/// \brief The mode of a name of kObsModeNames; std::invalid_argument naming
/// the choices otherwise.
inline ObsMode parse_obs_mode(std::string_view name) {
  std::string choices;
  for (const auto& [text, mode] : kObsModeNames) {
    if (name == text) return mode;
    choices += (choices.empty() ? "" : " or ") + std::string(text);
  }
  throw std::invalid_argument("obs must be " + choices + ", got '" + std::string(name) + "'");
}

/// \brief The name written back for a mode (its first in kObsModeNames).
constexpr const char* name_of(ObsMode mode) {
  for (const auto& [text, m] : kObsModeNames) {
    if (m == mode) return text;
  }
  return "unknown";
}

/// \brief Whether a mode shows the policy the ego image.
constexpr bool uses_image(ObsMode mode) { return mode == ObsMode::image; }
/// \brief Whether a mode shows the policy the visible keypoints.
constexpr bool uses_visible(ObsMode mode) { return mode == ObsMode::visible; }
/// \brief Whether what the policy observes depends on where the camera looks.
constexpr bool through_camera(ObsMode mode) { return mode != ObsMode::privileged; }

}  // namespace lookat::observation
