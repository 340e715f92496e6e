#include "eval/policy_actor.h"

#include <set>
#include <stdexcept>

#include "data/provenance.h"
#include "observation/observation.h"
#include "sim/world.h"

namespace lookat::eval {

Actor actor_of(policy::Policy& net, const robot::RobotModel& model, const std::vector<std::uint64_t>& seeds,
               const std::string& name) {
  data::require_same_robot(net.robot_model_hash(), model, name + " was trained for",
                           "evaluate it with the robot it was trained for, or train it again on this one");
  const std::set<std::uint64_t> evaluated(seeds.begin(), seeds.end());
  for (std::uint64_t seed : net.train_seeds()) {
    if (evaluated.count(seed)) {
      throw std::invalid_argument("seed " + std::to_string(seed) + " was used to collect the training data; choose "
                                  "evaluation seeds held out from them (lookat eval --seed)");
    }
  }
  Actor a;
  a.task = net.task();
  a.space = &net.space();
  a.rotation_frame = net.rotation_frame();  // world for runs from before the setting, as they were trained
  a.obs = net.config().obs;
  a.camera = sim::parse_view(net.camera());  // the policy's: ego, or a fixed-camera baseline's
  if (observation::uses_image(a.obs)) {
    a.image_width = net.image_width();
    a.image_height = net.image_height();
  }
  a.n_obs_steps = net.config().n_obs_steps;
  a.frame_stride = net.config().frame_stride;
  a.act = [&net](const std::vector<observation::Observation>& history, std::uint64_t noise_seed) {
    return net.act({history}, {noise_seed})[0];
  };
  a.on_worker_start = [] { policy::set_thread_count(1); };
  return a;
}

}  // namespace lookat::eval
