// The ablations of an evaluation (lookat eval --viewpoint, --image) and the
// names they give results, apart from the evaluation itself so that the study
// can name its evaluations without linking the policy.
#pragma once

#include <string>

namespace lookat::eval {

/// Who moves the viewpoint arm in a rollout.
enum class ViewpointMode {
  follow,  ///< the policy, as it was trained to
  hold,    ///< the policy for the first hold_after_s seconds, then nobody: it holds its pose
  expert,  ///< the expert's viewpoint rule on the live world (expert::ViewpointController)
};

/// Where the viewpoint arm goes: the policy's own camera, held still after
/// some seconds (0: it never leaves the parked start), or driven by the expert
/// while the policy keeps the gripper.
struct Viewpoint {
  ViewpointMode mode = ViewpointMode::follow;
  double hold_after_s = 0;  ///< hold only
  bool operator==(const Viewpoint&) const = default;
};

/// What image the policy is shown at each of its frames. Its camera moves as
/// the policy (or the viewpoint mode) commands either way, and the target in
/// view is measured on its own camera.
enum class ImageContent {
  seen,           ///< what its camera sees
  black,          ///< zeros: nothing to see
  other_rollout,  ///< what the camera saw at the same step of another rollout (EvalOptions::donor)
};

/// What an evaluation changes from the policy's own closed loop.
struct Ablation {
  Viewpoint viewpoint;
  ImageContent image = ImageContent::seen;
  bool none() const { return viewpoint.mode == ViewpointMode::follow && image == ImageContent::seen; }
  bool operator==(const Ablation&) const = default;
};

/// \brief "follow", "hold-after:T" (T seconds, e.g. hold-after:2.5) or "expert"; throws naming the forms.
Viewpoint parse_viewpoint(const std::string& text);
std::string to_string(const Viewpoint& viewpoint);
/// \brief "seen", "black" or "other-rollout"; throws naming the forms.
ImageContent parse_image_content(const std::string& text);
std::string to_string(ImageContent image);
/// \brief The evaluation folder's name: the checkpoint's, then "-hold-after-Ts"
/// or "-expert-viewpoint", then "-black-image" or "-other-image".
std::string eval_folder_name(const std::string& checkpoint_name, const Ablation& ablation);
/// \brief T of a held evaluation's folder name ("epoch_12-hold-after-1.1s": 1.1); 0 for any other name.
double hold_after_of_folder_name(const std::string& folder_name);

}  // namespace lookat::eval
