// A recorded episode's frames as its videos show them, for `lookat video` and
// `lookat browse`: the camera's view (the recorded image, or the camera
// rendered again from the recorded states where no images were recorded) and
// the overview, posed again from the states (it is never stored).
#pragma once

#include <memory>

#include "data/episode.h"
#include "robot/robot_model.h"
#include "sim/image.h"
#include "sim/world.h"

namespace lookat::view {

class EpisodeFrames {
 public:
  /// task and camera: the dataset's (DatasetInfo). The episode and the model
  /// must outlive this.
  EpisodeFrames(const std::string& task, const std::string& camera, const data::Episode& episode,
                const robot::RobotModel& model);

  int length() const { return episode_.length(); }
  bool has_images() const;
  /// The camera's view at step t: recorded, or rendered (96 x 96) when the
  /// episode has no images.
  sim::Image camera_view(int t);
  /// The overview camera at step t (the video's height).
  sim::Image overview(int t);
  /// The camera's view beside the overview, as lookat's videos show it.
  sim::Image side_by_side(int t);
  /// The share of the task's target the camera sees at step t.
  double target_visible_fraction(int t);

 private:
  size_t frame_bytes() const;    // of one recorded image (0 without images)
  void check_step(int t) const;  // out_of_range naming the episode's steps
  sim::World& posed_at(int t);  // made on first use; reset with the seed for the fixtures the states lack

  std::string task_;
  sim::View camera_;
  const data::Episode& episode_;
  const robot::RobotModel& model_;
  std::unique_ptr<sim::World> world_;
  int posed_ = -1;
};

}  // namespace lookat::view
