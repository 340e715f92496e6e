// The viewpoint ablation's setting (lookat eval --viewpoint) and the names it
// gives results, apart from the evaluation itself so that the study can name
// its evaluations without linking the policy.
#pragma once

#include <string>

namespace lookat::eval {

/// Where the viewpoint arm goes in a rollout: where the policy sends it
/// (follow), or there for the first hold_after_s seconds and then nowhere:
/// it holds its pose for the rest of the rollout (0: it never leaves the
/// parked start). The ablation that asks whether the policy uses its camera.
struct Viewpoint {
  bool hold = false;
  double hold_after_s = 0;
  bool operator==(const Viewpoint&) const = default;
};
/// \brief "follow" or "hold-after:T" (T seconds, e.g. hold-after:2.5); throws naming the forms.
Viewpoint parse_viewpoint(const std::string& text);
std::string to_string(const Viewpoint& viewpoint);
/// \brief The evaluation folder's name: the checkpoint's, with "-hold-after-Ts" when held.
std::string eval_folder_name(const std::string& checkpoint_name, const Viewpoint& viewpoint);

}  // namespace lookat::eval
