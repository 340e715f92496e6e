// Closed-loop rollouts of an actor on worker threads (rollouts.h).
#include "eval/rollouts.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <deque>
#include <exception>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <set>
#include <thread>

#include "base/statistics.h"
#include "data/dataset.h"
#include "data/provenance.h"
#include "env/action.h"
#include "expert/expert.h"
#include "ik/ik_solver.h"
#include "policy/clock.h"
#include "spaces/spaces.h"

namespace lookat::eval {

namespace {

// A rollout's record keeps each chunk as the actor answered it.
void keep_chunk(data::PredictedChunks& kept, const spaces::Space& space, long step,
                const std::vector<Eigen::VectorXd>& chunk) {
  if (kept.empty()) {
    kept.space = std::string(space.name);
    kept.horizon = static_cast<int>(chunk.size());
    kept.dim = chunk.empty() ? 0 : static_cast<int>(chunk.front().size());
  }
  kept.steps.push_back(step);
  for (const Eigen::VectorXd& action : chunk) kept.actions.insert(kept.actions.end(), action.begin(), action.end());
}

// The actor's clock: PolicyClock over the settings an actor has.
policy::PolicyClock clock_of(const Actor& actor) {
  policy::PolicyConfig config;
  config.n_obs_steps = actor.n_obs_steps;
  config.frame_stride = actor.frame_stride;
  return policy::PolicyClock(config);
}

// What a rollout's ablation needs besides its own world: the donor's world
// and episode, the expert's viewpoint controller.
struct AblationState {
  const data::Episode* donor = nullptr;
  sim::World* donor_world = nullptr;
  std::optional<expert::ViewpointController> expert_viewpoint;
};

// The viewpoint arm of a move's commands driven towards the expert's camera
// pose at the move's end, as the policy's action is its end: each control step
// a share of the way, at most the expert's joint speed limit; the gripper
// arm's are the move's.
void drive_viewpoint_arm(std::vector<robot::Config>& commands, expert::ViewpointController& controller,
                         const sim::World& world, ik::Solver& solver) {
  const double end_s = static_cast<double>(world.step_count() + static_cast<long>(commands.size())) / sim::kControlHz;
  const robot::Config aimed = controller.aim(world, solver, commands.back(), end_s);
  const double max_step = expert::Settings{}.max_joint_speed / sim::kControlHz;
  const int view = robot::arm_offset(robot::Arm::viewpoint);
  const robot::Config from = world.command();
  robot::Config now = from;
  for (size_t k = 0; k < commands.size(); ++k) {
    const double share = static_cast<double>(k + 1) / static_cast<double>(commands.size());
    now = robot::step_towards(now, from + share * (aimed - from), max_step);
    commands[k].segment<robot::kArmDofs>(view) = now.segment<robot::kArmDofs>(view);
  }
}

// One rollout in closed loop: observe every `stride` control steps (every
// step into the video), ask the actor when its actions have run out, reach
// each action over `stride` steps. Returns nothing when stopped.
std::optional<Rollout> run_rollout(const Actor& actor, const robot::RobotModel& model, sim::World& world,
                                   ik::Solver& solver, std::uint64_t seed, const Ablation& ablation,
                                   AblationState& state, Recording& recording, const std::function<bool()>& stop) {
  // The control step from which the policy no longer moves the viewpoint arm.
  const long hold_from = ablation.viewpoint.mode == ViewpointMode::hold
                             ? std::lround(ablation.viewpoint.hold_after_s * sim::kControlHz)
                             : std::numeric_limits<long>::max();
  const bool expert_viewpoint = ablation.viewpoint.mode == ViewpointMode::expert;
  const spaces::Space& space = *actor.space;
  const observation::ObsMode mode = actor.obs;
  const bool image_mode = observation::uses_image(mode);
  const bool sees_through_camera = observation::through_camera(mode);
  sim::Mp4Writer* video = recording.video.get();
  data::Episode* record = recording.keep_episode ? &recording.episode : nullptr;
  const policy::PolicyClock clock = clock_of(actor);
  Rollout rollout{seed, false, 0, 0};
  std::vector<double> target_fractions;  // at each policy frame
  policy::ObservationHistory<observation::Observation> history(clock);
  std::deque<Eigen::VectorXd> queued;  // actions of the current answer still to execute
  std::deque<robot::Config> commands;  // control steps of the current action still to send
  world.reset(seed);
  if (expert_viewpoint) state.expert_viewpoint.emplace(world);
  if (state.donor) state.donor_world->reset(state.donor->seed);  // the donor's fixtures
  // The image the policy is shown: its camera's, or the ablation's stand-in.
  const auto shown = [&](const sim::Image& seen) -> sim::Image {
    switch (ablation.image) {
      case ImageContent::seen: break;
      case ImageContent::black:
        return {seen.width, seen.height, std::vector<std::uint8_t>(seen.rgb.size(), 0)};
      case ImageContent::other_rollout: {
        const int step = std::min(rollout.steps, state.donor->length() - 1);
        state.donor_world->set_pose(state.donor->qpos[step], state.donor->object[step]);
        return state.donor_world->render(actor.camera);
      }
    }
    return seen;
  };
  const auto observe = [&] {
    const bool policy_frame = clock.is_policy_frame(rollout.steps);
    if (!policy_frame && !video) return;
    // One render of the actor's camera serves the actor and the video (which
    // shows what the camera sees, whatever the policy is shown).
    sim::Image seen;
    if ((image_mode && policy_frame) || video) seen = world.render(actor.camera);
    if (video) video->add(sim::video_frame(seen, world.render(sim::View::overview, sim::kOverviewWidth, sim::kVideoHeight)));
    if (!policy_frame) return;
    // Only where the actor sees through the camera: privileged rollouts render nothing (and need no GL).
    if (sees_through_camera) target_fractions.push_back(world.target_visible_fraction(actor.camera));
    const std::vector<double> objects = world.object_state();
    const std::vector<double> visible =
        observation::uses_visible(mode) ? world.visible_state(actor.camera) : std::vector<double>();
    const sim::Image image_shown = image_mode ? shown(seen) : sim::Image{};
    const std::span<const std::uint8_t> image =
        image_mode ? std::span<const std::uint8_t>(image_shown.rgb) : std::span<const std::uint8_t>();
    history.push(observation::observe(mode, space, model, {world.configuration(), objects, image, visible},
                                      actor.rotation_frame));
  };
  observe();
  for (int chunk = 0;;) {
    if (stop()) return std::nullopt;
    if (queued.empty() && commands.empty()) {
      const std::uint64_t noise_seed = rollout_noise_seed(seed, chunk++);
      const std::vector<Eigen::VectorXd> actions = actor.act(history.frames(), noise_seed);
      if (actions.empty()) throw std::runtime_error("the actor answered no actions");
      for (const Eigen::VectorXd& a : actions) {
        if (a.size() != space.dim) {
          throw std::invalid_argument("the actor's actions must have " + std::to_string(space.dim) + " numbers (space " +
                                      std::string(space.name) + "), got " + std::to_string(a.size()));
        }
      }
      queued.assign(actions.begin(), actions.end());
      if (record) keep_chunk(record->chunks, space, rollout.steps, actions);
    }
    if (commands.empty()) {
      env::Move m = env::plan_move(space, solver, queued.front(), world.command(), clock.stride(),
                                   expert_viewpoint || rollout.steps >= hold_from, actor.rotation_frame);
      if (expert_viewpoint) drive_viewpoint_arm(m.commands, *state.expert_viewpoint, world, solver);
      queued.pop_front();
      rollout.ik_failures += !m.converged;
      commands.assign(m.commands.begin(), m.commands.end());
    }
    if (record) {
      record->qpos.push_back(world.configuration());
      record->object.push_back(world.object_state());
      record->actions.push_back(commands.front());
    }
    world.step(commands.front());
    commands.pop_front();
    ++rollout.steps;
    if (world.success() || rollout.steps >= world.episode_limit()) {
      rollout.success = world.success();
      if (sees_through_camera) rollout.target_in_view = sim::summarise_target_in_view(target_fractions).in_view_share();
      return rollout;
    }
    observe();
  }
}

}  // namespace

bool run_rollouts(const Actor& actor, const robot::RobotModel& model, const std::vector<std::uint64_t>& seeds,
                  int workers, const Ablation& ablation, const DonorRollouts* donors,
                  const std::function<Recording(std::uint64_t)>& recording,
                  const std::function<void(const Rollout&, Recording&)>& finished, const std::function<bool()>& stop) {
  if (actor.space == nullptr || !actor.act) throw std::invalid_argument("an actor needs a space and an act function");
  if (workers <= 0) throw std::invalid_argument("workers must be at least 1");
  if (actor.n_obs_steps < 1 || actor.frame_stride < 1) {
    throw std::invalid_argument("an actor's n_obs_steps and frame_stride must be at least 1");
  }
  observation::check_camera(actor.obs, *actor.space, sim::view_name(actor.camera));
  if (ablation.image != ImageContent::seen && !observation::uses_image(actor.obs)) {
    throw std::invalid_argument("--image " + to_string(ablation.image) + " changes the policy's image, and this policy "
                                "observes " + observation::name_of(actor.obs) + ", no image: evaluate it with --image seen");
  }
  if (ablation.image == ImageContent::other_rollout && (donors == nullptr || donors->by_seed.empty())) {
    throw std::invalid_argument("--image other-rollout needs the saved rollouts whose images to show (--donor)");
  }
  if (ablation.viewpoint.mode != ViewpointMode::follow && !actor.space->viewpoint_arm) {
    throw std::invalid_argument("--viewpoint " + to_string(ablation.viewpoint) + " moves the viewpoint arm, and the " +
                                std::string(actor.space->name) + " space has none: evaluate it with --viewpoint follow");
  }
  std::vector<std::uint64_t> pending(seeds.rbegin(), seeds.rend());  // pop_back gives them in order
  sim::WorldSettings settings;
  if (observation::uses_image(actor.obs)) settings = {actor.image_width, actor.image_height, false};

  std::mutex mutex;  // guards pending, finished, failure
  std::exception_ptr failure;
  std::atomic<bool> stopped = false, failed = false;  // read by every worker at each step, without the lock
  const auto work = [&] {
    try {
      if (actor.on_worker_start) actor.on_worker_start();
      sim::World world(actor.task, model, settings);
      ik::Solver solver(model);
      std::optional<sim::World> donor_world;
      if (ablation.image == ImageContent::other_rollout) donor_world.emplace(actor.task, model, settings);
      for (;;) {
        std::uint64_t seed = 0;
        {
          const std::lock_guard lock(mutex);
          if (pending.empty() || failed || stopped) return;
          seed = pending.back();
          pending.pop_back();
        }
        Recording record = recording ? recording(seed) : Recording{};
        const auto stop_now = [&] { return stopped || failed || stop(); };
        AblationState state;
        if (donor_world) {
          state.donor = &donors->donor_of(seed);
          state.donor_world = &*donor_world;
        }
        const std::optional<Rollout> r =
            run_rollout(actor, model, world, solver, seed, ablation, state, record, stop_now);
        if (!r) {
          stopped = true;
          return;
        }
        if (record.video) record.video->finish();
        const std::lock_guard lock(mutex);
        finished(*r, record);
      }
    } catch (...) {
      const std::lock_guard lock(mutex);
      if (!failure) failure = std::current_exception();
      failed = true;
    }
  };
  {
    std::vector<std::jthread> threads;
    for (int i = 1; i < std::min<int>(workers, static_cast<int>(pending.size())); ++i) threads.emplace_back(work);
    work();
  }
  if (failure) std::rethrow_exception(failure);
  return !stopped;
}

const data::Episode& DonorRollouts::donor_of(std::uint64_t seed) const {
  auto next = by_seed.upper_bound(seed);
  if (next == by_seed.end()) next = by_seed.begin();
  if (next == by_seed.end() || next->first == seed) {
    throw std::invalid_argument("the donor rollouts hold no rollout but seed " + std::to_string(seed) +
                                "'s own; save at least two (lookat eval --save-rollouts)");
  }
  return next->second;
}

DonorRollouts load_donor_rollouts(const std::filesystem::path& path, const std::string& task) {
  const std::filesystem::path file = std::filesystem::is_directory(path) ? path / "rollouts.h5" : path;
  if (!std::filesystem::exists(file)) {
    throw std::invalid_argument(file.string() + " does not exist: the donor rollouts come from an evaluation run with "
                                "--save-rollouts (lookat eval RUN --save-rollouts --out DIR, then --donor DIR)");
  }
  const data::DatasetReader reader(file);
  if (reader.info().task != task) {
    throw std::invalid_argument(file.string() + " holds rollouts of " + reader.info().task + ", and the policy does " +
                                task + ": give rollouts of its own task");
  }
  DonorRollouts donors;
  for (int i = 0; i < reader.info().num_demos; ++i) {
    data::Episode e = reader.episode(i, /*images=*/false);
    if (e.length() == 0) continue;
    const std::uint64_t seed = e.seed;
    donors.by_seed.emplace(seed, std::move(e));
  }
  if (donors.by_seed.size() < 2) {
    throw std::invalid_argument(file.string() + " holds " + std::to_string(donors.by_seed.size()) +
                                " rollouts; another rollout's images need at least two");
  }
  return donors;
}

std::uint64_t rollout_noise_seed(std::uint64_t rollout_seed, int chunk) {
  return rollout_seed * 1000003ULL + static_cast<std::uint64_t>(chunk);
}

Outcome outcome_of(const std::vector<Rollout>& rollouts) {
  Outcome s;
  int early_successes = 0, measured = 0;
  double in_view = 0;
  std::vector<double> durations;
  for (const Rollout& r : rollouts) {
    if (std::isfinite(r.target_in_view)) {
      ++measured;
      in_view += r.target_in_view;
    }
    if (r.success) {
      ++s.successes;
      early_successes += r.steps <= kPaperEpisodeLimit;
      durations.push_back(r.steps);
    }
  }
  s.episodes = static_cast<int>(rollouts.size());
  if (s.episodes == 0) return s;
  s.success_rate = static_cast<double>(s.successes) / s.episodes;
  s.success_ci95 = base::wilson_interval(s.successes, s.episodes);
  s.success_rate_paper_limit = static_cast<double>(early_successes) / s.episodes;
  if (measured) s.visible_fraction = in_view / measured;
  const base::MeanSd duration = base::mean_and_sample_sd(durations);
  s.duration_mean_steps = duration.mean;
  s.duration_std_steps = duration.sd;
  return s;
}

}  // namespace lookat::eval
