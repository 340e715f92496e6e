#include "analysis/target_view.h"

#include <nlohmann/json.hpp>
#include <stdexcept>

#include "data/dataset.h"

namespace lookat::analysis {

ReplayCamera parse_replay_camera(const std::string& name) {
  if (name == "parked") return {sim::View::ego, true};
  try {
    return {sim::parse_view(name), false};
  } catch (const std::invalid_argument&) {
    std::string names;
    for (const auto& n : replay_camera_names()) names += (names.empty() ? "" : ", ") + n;
    throw std::invalid_argument("unknown camera '" + name + "'; choose one of " + names);
  }
}

std::string replay_camera_name(const ReplayCamera& camera) {
  return camera.parked ? "parked" : sim::view_name(camera.view);
}

std::vector<std::string> replay_camera_names() {
  std::vector<std::string> names = sim::view_names();
  names.push_back("parked");
  return names;
}

long DatasetVisibility::frames() const {
  long n = 0;
  for (const auto& e : episodes) n += e.target.frames;
  return n;
}

double DatasetVisibility::visible_fraction() const {
  long in_view = 0;
  for (const auto& e : episodes) in_view += e.target.frames_in_view;
  return frames() ? static_cast<double>(in_view) / frames() : 0.0;
}

double DatasetVisibility::first_frame_visible_fraction() const {
  long first = 0;
  for (const auto& e : episodes) first += e.target.first_frame_in_view;
  return episodes.empty() ? 0.0 : static_cast<double>(first) / episodes.size();
}

std::string DatasetVisibility::to_json() const {
  nlohmann::json per_episode = nlohmann::json::array();
  for (const auto& e : episodes) {
    per_episode.push_back({{"seed", e.seed},
                           {"frames", e.target.frames},
                           {"visible_fraction", e.target.in_view_share()},
                           {"mean_pixel_fraction", e.target.mean_fraction},
                           {"first_frame_visible", e.target.first_frame_in_view}});
  }
  const nlohmann::json j = {{"task", task},
                            {"camera", camera},
                            {"in_view_threshold", sim::kTargetInViewFraction},
                            {"frames", frames()},
                            {"visible_fraction", visible_fraction()},
                            {"first_frame_visible_fraction", first_frame_visible_fraction()},
                            {"per_episode", per_episode}};
  return j.dump(2);
}

DatasetVisibility measure_visibility(const std::filesystem::path& dataset, const ReplayCamera& camera,
                                     const robot::RobotModel& model, const std::function<void(long, long)>& progress) {
  const data::DatasetReader reader(dataset);
  const data::DatasetInfo& info = reader.info();
  sim::World world(info.task, model);
  if (world.object_labels() != info.object_labels) {
    throw std::runtime_error(dataset.string() + ": its object state does not match task " + info.task +
                             "'s (recorded with another version of the task?)");
  }
  DatasetVisibility out{info.task, replay_camera_name(camera), {}};
  long done = 0;
  for (int i = 0; i < info.num_demos; ++i) {
    const data::Episode e = reader.episode(i, /*images=*/false);
    world.reset(e.seed);  // places the fixtures the object state does not hold
    std::vector<double> fractions;
    for (int t = 0; t < e.length(); ++t) {
      robot::Config c = e.qpos[t];
      if (camera.parked) {
        const int o = robot::arm_offset(robot::Arm::viewpoint);
        c.segment(o, robot::kArmDofs) = e.qpos.front().segment(o, robot::kArmDofs);
      }
      world.set_pose(c, e.object[t]);
      fractions.push_back(world.target_visible_fraction(camera.view));
      if (progress) progress(++done, info.total_steps);
    }
    out.episodes.push_back({e.seed, sim::summarise_target_in_view(fractions), fractions});
  }
  return out;
}

}  // namespace lookat::analysis
