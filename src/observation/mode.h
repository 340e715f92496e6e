// What the policy observes: the mode, below both observation and policy so
// that the policy's settings and the observation contract share one enum.
// Header only: the policy-only GPU build (LOOKAT_POLICY_ONLY) needs it too.
#pragma once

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

/// \brief Whether a mode shows the policy the ego image.
constexpr bool uses_image(ObsMode mode) { return mode == ObsMode::image; }
/// \brief Whether a mode shows the policy the visible keypoints.
constexpr bool uses_visible(ObsMode mode) { return mode == ObsMode::visible; }
/// \brief Whether what the policy observes depends on where the camera looks.
constexpr bool through_camera(ObsMode mode) { return mode != ObsMode::privileged; }

}  // namespace lookat::observation
