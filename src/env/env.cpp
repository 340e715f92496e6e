// A task as an environment (env.h).
#include "env/env.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "env/action.h"
#include "ik/ik_solver.h"

namespace lookat::env {

struct Env::Impl {
  EnvOptions o;
  sim::World world;
  ik::Solver solver;
  bool running = false;  // between reset and the end of the episode (step())
  bool started = false;  // reset at least once (step_command())
  Impl(const EnvOptions& options, const robot::RobotModel& model)
      : o(options), world(options.task, model, sim::WorldSettings{options.image_size, options.image_size, false}),
        solver(model) {}

  EnvStep observe() {
    EnvStep s;
    const observation::ObsMode mode = o.obs;
    const robot::Config q = world.configuration();
    const std::vector<double> objects = world.object_state();
    sim::Image image;
    if (observation::uses_image(mode)) image = world.render(o.camera);
    const std::vector<double> visible = observation::uses_visible(mode) ? world.visible_state(o.camera) : std::vector<double>();
    s.observation = observation::observe(mode, *o.space, world.model(), {q, objects, image.rgb, visible}, o.rotation_frame);
    s.qpos = q;
    s.success = world.success();
    s.steps = world.step_count();
    if (observation::through_camera(mode)) {
      s.target_visible_fraction = world.target_visible_fraction(o.camera);
      s.target_in_view = s.target_visible_fraction >= sim::kTargetInViewFraction;
    } else {
      s.target_visible_fraction = std::numeric_limits<double>::quiet_NaN();
    }
    return s;
  }

  // A step's end: terminated at success, rewarded at the step the task first
  // succeeds, truncated at max_steps without success.
  void settle(EnvStep& out, bool had_succeeded, int max_steps) {
    out.terminated = out.success;
    out.reward = out.success && !had_succeeded ? 1.0 : 0.0;
    out.truncated = !out.success && out.steps >= max_steps;
    running = !out.terminated && !out.truncated;
  }
};

Env::Env(const EnvOptions& o) {
  const robot::RobotModel& model = robot::required(o.model, "the environment");
  if (o.space == nullptr) throw std::invalid_argument("the environment has no state-action space: set its space");
  if (o.image_size < 8 || o.image_size > 1024) {
    throw std::invalid_argument("image_size must be within [8, 1024], got " + std::to_string(o.image_size));
  }
  if (o.frame_stride < 1) throw std::invalid_argument("frame_stride must be at least 1, got " + std::to_string(o.frame_stride));
  if (o.max_steps < 0) throw std::invalid_argument("max_steps must be 0 (the task's limit) or more");
  observation::check_camera(o.obs, *o.space, sim::view_name(o.camera));
  impl_ = std::make_unique<Impl>(o, model);
}

Env::~Env() = default;
Env::Env(Env&&) noexcept = default;

EnvStep Env::reset(std::uint64_t seed) {
  impl_->world.reset(seed);
  impl_->running = impl_->started = true;
  return impl_->observe();
}

EnvStep Env::step(const Eigen::VectorXd& action) {
  Impl& s = *impl_;
  if (!s.running) throw std::logic_error("step() needs reset() first (and again after an episode ends)");
  if (action.size() != s.o.space->dim) {
    throw std::invalid_argument("an action of space " + std::string(s.o.space->name) + " has " +
                                std::to_string(s.o.space->dim) + " numbers, got " + std::to_string(action.size()));
  }
  const Move m = plan_move(*s.o.space, s.solver, action, s.world.command(), s.o.frame_stride, false,
                           s.o.rotation_frame);
  for (const robot::Config& q : m.commands) {
    s.world.step(q);
    if (s.world.success() || s.world.step_count() >= max_steps()) break;
  }
  EnvStep out = s.observe();
  out.ik_converged = m.converged;
  s.settle(out, /*had_succeeded=*/false, max_steps());  // step() runs only until the episode ends
  return out;
}

EnvStep Env::step_command(const robot::Config& command) {
  Impl& s = *impl_;
  if (!s.started) throw std::logic_error("step_command() needs reset() first");
  if (s.world.step_count() >= max_steps()) {
    throw std::logic_error("the episode reached max_steps (" + std::to_string(max_steps()) + "): reset() it");
  }
  const bool had_succeeded = s.world.success();
  s.world.step(command);
  EnvStep out = s.observe();
  s.settle(out, had_succeeded, max_steps());
  return out;
}

sim::Image Env::render(sim::View view, int width, int height) {
  if (width <= 0 || height <= 0) return impl_->world.render(view, 256, 256);
  return impl_->world.render(view, width, height);
}

const EnvOptions& Env::options() const { return impl_->o; }
int Env::action_dim() const { return impl_->o.space->dim; }
int Env::state_dim() const { return static_cast<int>(state_labels().size()); }
int Env::max_steps() const { return impl_->o.max_steps > 0 ? impl_->o.max_steps : impl_->world.episode_limit(); }
spaces::Bounds Env::action_bounds() const { return spaces::bounds(*impl_->o.space, impl_->world.model()); }
const sim::World& Env::world() const { return impl_->world; }

std::vector<std::string> Env::state_labels() const {
  std::vector<std::string> labels = spaces::labels(*impl_->o.space);
  const observation::ObsMode mode = impl_->o.obs;
  std::vector<std::string> extra;
  if (mode == observation::ObsMode::privileged) extra = impl_->world.object_labels();
  if (observation::uses_visible(mode)) extra = impl_->world.visible_labels();
  labels.insert(labels.end(), extra.begin(), extra.end());
  return labels;
}

}  // namespace lookat::env
