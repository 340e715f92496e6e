#include "teleop/session.h"

#include <algorithm>
#include <stdexcept>

#include "base/atomic_file.h"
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

Viewpoint parse_viewpoint(std::string_view name) {
  if (name == "lookat") return Viewpoint::lookat;
  if (name == "manual") return Viewpoint::manual;
  throw std::invalid_argument("unknown viewpoint '" + std::string(name) + "'; choose lookat or manual");
}

Session::Session(sim::World& world, ik::Solver& solver, std::uint64_t seed, Viewpoint viewpoint)
    : world_(world), solver_(solver), viewpoint_(viewpoint) {
  world_.reset(seed);
  command_ = world_.command();
  const robot::Kinematics k = robot::forward_kinematics(world_.model(), command_);
  p_world_tcp_ = k.tcp.p_world;
  R_world_tcp_ = k.tcp.R_world;
  p_world_cam_ = k.camera.p_world;
  R_world_cam_ = k.camera.R_world;
  width_ = command_[robot::kGripper];
}

double Session::time_s() const { return world_.step_count() * kDt; }

robot::Config Session::step(const Command& c) {
  const robot::RobotModel& model = world_.model();
  const robot::Vec3 p_target = p_world_tcp_ + kMaxLinearSpeed * kDt * robot::Vec3(c[Axis::x], c[Axis::y], c[Axis::z]);
  const robot::Mat3 R_target =
      R_world_tcp_ * geometry::exp_so3(kMaxAngularSpeed * kDt * robot::Vec3(c[Axis::roll], c[Axis::pitch], c[Axis::yaw]));
  width_ = std::clamp(width_ + kMaxGripperSpeed * kDt * c[Axis::gripper], 0.0, model.gripper_max_width);
  const robot::Vec3 camera_move = kMaxLinearSpeed * kDt * robot::Vec3(c[Axis::cam_x], c[Axis::cam_y], c[Axis::cam_z]);
  ik::Result r;
  robot::Vec3 p_cam_target = p_world_cam_;
  robot::Mat3 R_cam_target = R_world_cam_;
  if (viewpoint_ == Viewpoint::lookat) {
    // Within the arms' reach of each other: past it the IK only strains.
    offset_ = (offset_ + camera_move).cwiseMax(robot::Vec3::Constant(-0.6)).cwiseMin(robot::Vec3::Constant(0.6));
    r = solver_.solve(ik::LookAtTarget{p_target, R_target, p_target + offset_}, command_);
  } else {
    // Pan about the world's z, tilt about the camera's own image-right (y) axis.
    p_cam_target += camera_move;
    R_cam_target = geometry::exp_so3(robot::Vec3(0, 0, kMaxAngularSpeed * kDt * c[Axis::cam_pan])) * R_world_cam_ *
                   geometry::exp_so3(robot::Vec3(0, kMaxAngularSpeed * kDt * c[Axis::cam_tilt], 0));
    r = solver_.solve(ik::EeTarget{p_target, R_target, p_cam_target, R_cam_target}, command_);
  }
  // A real arm's speed limit, the expert's.
  robot::Config next = robot::step_towards(command_, r.q, expert::Settings{}.max_joint_speed * kDt);
  next[robot::kGripper] = width_;
  command_ = next;
  // The targets stay where the arms can follow: past a limit they stop there
  // rather than running away from the arms.
  if (r.status != ik::Status::converged) {
    const robot::Kinematics k = robot::forward_kinematics(model, r.q);
    p_world_tcp_ = k.tcp.p_world;
    R_world_tcp_ = k.tcp.R_world;
    p_world_cam_ = k.camera.p_world;
    R_world_cam_ = k.camera.R_world;
  } else {
    p_world_tcp_ = p_target;
    R_world_tcp_ = R_target;
    p_world_cam_ = p_cam_target;
    R_world_cam_ = R_cam_target;
  }
  world_.step(command_);
  return command_;
}

fs::path parts_folder(const fs::path& out) { return fs::path(out.string() + ".teleop-parts"); }

namespace {

// The saved episodes of a recording, in the order they were saved.
std::vector<fs::path> saved_parts(const fs::path& parts) {
  std::vector<std::pair<int, fs::path>> found;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(parts, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("episode_", 0) == 0 && entry.path().extension() == ".h5") {
      found.emplace_back(std::stoi(name.substr(8)), entry.path());
    }
  }
  std::sort(found.begin(), found.end());
  std::vector<fs::path> out;
  for (auto& [index, path] : found) out.push_back(path);
  return out;
}

void merge(const RecordOptions& o, const robot::RobotModel& model, const std::vector<fs::path>& saved,
           std::uint64_t first_seed) {
  const data::DatasetInfo info = expert::dataset_info(o.task, model, o.image_width, o.image_height,
                                                      sim::view_name(sim::View::ego), first_seed,
                                                      static_cast<int>(saved.size()));
  data::merge_episode_files(o.out, saved, info);
  fs::remove_all(parts_folder(o.out));
}

}  // namespace

RecordProgress record(sim::World& world, const RecordOptions& o, Input& input,
                      const std::function<bool(const RecordProgress&)>& after_step,
                      const std::function<void(const RecordProgress&)>& on_episode) {
  base::refuse_to_overwrite(o.out, o.force);
  const fs::path parts = parts_folder(o.out);
  if (const auto left = saved_parts(parts); !left.empty()) {
    throw std::runtime_error(parts.string() + " holds " + std::to_string(left.size()) +
                             " saved episode(s) of a recording that did not finish; merge them into " +
                             o.out.string() + " with lookat teleop --task " + o.task + " --out " + o.out.string() +
                             " --recover, or delete the folder to drop them");
  }
  fs::remove_all(parts);
  fs::create_directories(parts);
  ik::Solver solver(world.model());
  RecordProgress progress;
  std::vector<fs::path> saved;
  std::uint64_t seed = o.seed;
  auto session = std::make_unique<Session>(world, solver, seed, o.viewpoint);
  data::Episode episode;
  const auto begin_episode = [&] {
    episode = data::Episode{};
    episode.seed = seed;
    episode.source = "teleop";
    episode.image_width = o.image_width;
    episode.image_height = o.image_height;
    progress.episode_steps = 0;
    progress.t_s = 0;
  };
  begin_episode();
  Command command;
  while (!input.finished()) {
    if (const std::optional<Action> action = input.poll(session->time_s(), command)) {
      if (*action == Action::quit) break;
      if (*action == Action::save && episode.length() > 0) {
        episode.success = world.success();
        saved.push_back(parts / ("episode_" + std::to_string(saved.size()) + ".h5"));
        data::write_episode_file(saved.back(), episode);
        ++progress.saved;
      } else {
        ++progress.discarded;
      }
      command = Command{};  // a new episode starts at rest
      ++seed;
      session = std::make_unique<Session>(world, solver, seed, o.viewpoint);
      begin_episode();
      if (on_episode) on_episode(progress);
      continue;
    }
    if (input.finished()) break;  // a script's last events set axes no step uses
    expert::record_observation(world, episode);
    episode.actions.push_back(session->step(command));
    ++progress.steps;
    ++progress.episode_steps;
    progress.t_s = session->time_s();
    progress.success = world.success();
    if (after_step && !after_step(progress)) break;
  }
  if (saved.empty()) {
    fs::remove_all(parts);
    throw std::runtime_error("the recording saved no episode, so nothing was written (save one with the save action: "
                             "{\"t\": ..., \"action\": \"save\"} in a script, Enter on the keyboard)");
  }
  merge(o, world.model(), saved, o.seed);
  return progress;
}

RecordProgress run_script(const RecordOptions& o, const std::vector<ScriptEvent>& events,
                          const std::function<void(const RecordProgress&)>& on_episode,
                          const std::function<bool()>& stop) {
  sim::World world(o.task, robot::required(o.model, "lookat teleop"),
                   sim::WorldSettings{o.image_width, o.image_height, false});
  ScriptInput input(events);
  const auto go_on = [&](const RecordProgress&) { return !(stop && stop()); };
  return record(world, o, input, go_on, on_episode);
}

int recover(const RecordOptions& options) {
  base::refuse_to_overwrite(options.out, options.force);
  const std::vector<fs::path> saved = saved_parts(parts_folder(options.out));
  if (saved.empty()) throw std::runtime_error(parts_folder(options.out).string() + " holds no saved episode to recover");
  const data::Episode first = data::read_episode_file(saved.front());
  RecordOptions o = options;
  o.image_width = first.image_width;
  o.image_height = first.image_height;
  merge(o, robot::required(o.model, "lookat teleop --recover"), saved, first.seed);
  return static_cast<int>(saved.size());
}

}  // namespace lookat::teleop
