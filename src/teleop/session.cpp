#include "teleop/session.h"

#include <algorithm>
#include <stdexcept>

#include "data/dataset.h"
#include "expert/collect.h"
#include "expert/expert.h"
#include "geometry/rotation.h"
#include "robot/kinematics.h"

namespace lookat::teleop {
namespace fs = std::filesystem;

namespace {
constexpr double kDt = 1.0 / sim::kControlHz;
}  // namespace

Session::Session(sim::World& world, ik::Solver& solver, std::uint64_t seed) : world_(world), solver_(solver) {
  world_.reset(seed);
  command_ = world_.command();
  const robot::Kinematics k = robot::forward_kinematics(world_.model(), command_);
  p_world_tcp_ = k.tcp.p_world;
  R_world_tcp_ = k.tcp.R_world;
  width_ = command_[robot::kGripper];
}

double Session::time_s() const { return world_.step_count() * kDt; }

robot::Config Session::step(const Command& c) {
  const robot::RobotModel& model = world_.model();
  const robot::Vec3 p_target = p_world_tcp_ + kMaxLinearSpeed * kDt * robot::Vec3(c[Axis::x], c[Axis::y], c[Axis::z]);
  const robot::Mat3 R_target =
      R_world_tcp_ * geometry::exp_so3(kMaxAngularSpeed * kDt * robot::Vec3(c[Axis::roll], c[Axis::pitch], c[Axis::yaw]));
  width_ = std::clamp(width_ + kMaxGripperSpeed * kDt * c[Axis::gripper], 0.0, model.gripper_max_width);
  const ik::Result r = solver_.solve(ik::LookAtTarget{p_target, R_target, p_target + kCameraOffset}, command_);
  // A real arm's speed limit, the expert's.
  robot::Config next = robot::step_towards(command_, r.q, expert::Settings{}.max_joint_speed * kDt);
  next[robot::kGripper] = width_;
  command_ = next;
  // The target stays where the arm can follow: past a limit it stops there
  // rather than running away from the gripper.
  if (r.status != ik::Status::converged) {
    const robot::Kinematics k = robot::forward_kinematics(model, r.q);
    p_world_tcp_ = k.tcp.p_world;
    R_world_tcp_ = k.tcp.R_world;
  } else {
    p_world_tcp_ = p_target;
    R_world_tcp_ = R_target;
  }
  world_.step(command_);
  return command_;
}

ScriptedResult run_script(const ScriptedOptions& o, const std::vector<ScriptEvent>& events,
                          const std::function<void(const ScriptedResult&)>& on_episode) {
  if (fs::exists(o.out) && !o.force) throw std::runtime_error(o.out.string() + " already exists; pass --force to overwrite it");
  const fs::path parts = fs::path(o.out.string() + ".teleop-parts");
  fs::remove_all(parts);
  fs::create_directories(parts);
  sim::World world(o.task, sim::WorldSettings{o.image_width, o.image_height, false});
  ik::Solver solver(world.model());
  ScriptedResult result;
  std::vector<fs::path> saved;
  std::uint64_t seed = o.seed;
  auto session = std::make_unique<Session>(world, solver, seed);
  data::Episode episode;
  const auto begin_episode = [&] {
    episode = data::Episode{};
    episode.seed = seed;
    episode.source = "teleop";
    episode.image_width = o.image_width;
    episode.image_height = o.image_height;
  };
  const auto next_episode = [&] {
    ++seed;
    session = std::make_unique<Session>(world, solver, seed);
    begin_episode();
    if (on_episode) on_episode(result);
  };
  begin_episode();
  Command command;
  for (const ScriptEvent& e : events) {
    while (session->time_s() + 1e-9 < e.t) {  // run up to the event's time
      expert::record_observation(world, episode);
      episode.actions.push_back(session->step(command));
      ++result.steps;
    }
    if (e.axis) {
      command[*e.axis] = e.value;
      continue;
    }
    if (*e.action == Action::quit) break;
    if (*e.action == Action::save && episode.length() > 0) {
      episode.success = world.success();
      saved.push_back(parts / ("episode_" + std::to_string(saved.size()) + ".h5"));
      data::write_episode_file(saved.back(), episode);
      ++result.saved;
    } else {
      ++result.discarded;
    }
    command = Command{};  // a new episode starts at rest
    next_episode();
  }
  if (saved.empty()) {
    fs::remove_all(parts);
    throw std::runtime_error("the input script saved no episode (it needs {\"t\": ..., \"action\": \"save\"})");
  }
  const data::DatasetInfo info = expert::dataset_info(o.task, o.image_width, o.image_height,
                                                      sim::view_name(sim::View::ego), o.seed, result.saved);
  data::merge_episode_files(o.out, saved, info);
  fs::remove_all(parts);
  return result;
}

}  // namespace lookat::teleop
