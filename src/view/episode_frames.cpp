// A recorded episode's frames (episode_frames.h).
#include "view/episode_frames.h"

#include <stdexcept>

#include "sim/media.h"

namespace lookat::view {

EpisodeFrames::EpisodeFrames(const std::string& task, const std::string& camera, const data::Episode& episode,
                             const robot::RobotModel& model)
    : task_(task), camera_(sim::parse_view(camera)), episode_(episode), model_(model) {}

size_t EpisodeFrames::frame_bytes() const {
  return static_cast<size_t>(episode_.image_width) * episode_.image_height * 3;
}

bool EpisodeFrames::has_images() const {
  return frame_bytes() > 0 && episode_.rgb.size() >= frame_bytes() * episode_.length();
}

void EpisodeFrames::check_step(int t) const {
  if (t < 0 || t >= length()) {
    throw std::out_of_range("step " + std::to_string(t) + " is not in 0.." + std::to_string(length() - 1));
  }
}

sim::World& EpisodeFrames::posed_at(int t) {
  check_step(t);
  if (!world_) {
    world_ = std::make_unique<sim::World>(task_, model_);
    world_->reset(episode_.seed);  // the fixtures the object state lacks
  }
  if (posed_ != t) world_->set_pose(episode_.qpos[t], episode_.object[t]);
  posed_ = t;
  return *world_;
}

sim::Image EpisodeFrames::camera_view(int t) {
  if (!has_images()) return posed_at(t).render(camera_, 96, 96);
  check_step(t);
  const auto first = episode_.rgb.begin() + static_cast<std::ptrdiff_t>(t * frame_bytes());
  return {episode_.image_width, episode_.image_height,
          std::vector<std::uint8_t>(first, first + static_cast<std::ptrdiff_t>(frame_bytes()))};
}

sim::Image EpisodeFrames::overview(int t) {
  return posed_at(t).render(sim::View::overview, sim::kOverviewWidth, sim::kVideoHeight);
}

sim::Image EpisodeFrames::side_by_side(int t) { return sim::video_frame(camera_view(t), overview(t)); }

double EpisodeFrames::target_visible_fraction(int t) { return posed_at(t).target_visible_fraction(camera_); }

}  // namespace lookat::view
