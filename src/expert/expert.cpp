#include "expert/expert.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "geometry/rotation.h"
#include "robot/kinematics.h"

namespace lookat::expert {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kOpen = 0.085;
// pick_place's glance: the camera over the table's far end, looking through
// the waiting gripper at the table, which it then sees whole. kSurveyS is at
// least one executed action chunk of the cpu preset (8 policy steps of 0.1 s).
const Vec3 kSurvey(0.30, 0.0, 0.74);

// A range the plan draws a number from; the viewpoint controller takes its middle.
struct Range {
  double lo, hi;
  double mid() const { return 0.5 * (lo + hi); }
};
constexpr Range kSurveyS{0.9, 1.1};
// pick_place's vantage point beside the cube, towards the goal: azimuth (rad)
// and distance (m) from 0.7 cube + 0.3 goal, height (m); while carrying, the
// camera drifts by kPickDrift of the cube's way to the goal.
constexpr Range kPickAzimuth{-0.6, 0.6}, kPickDistance{0.22, 0.30}, kPickHeight{0.30, 0.40}, kPickDrift{0.3, 0.6};
// The microwave's vantage point: this far from the handle (m, each axis),
// following kMicrowaveFollow of the handle's way as the door swings.
constexpr Range kMicrowaveViewX{0.10, 0.18}, kMicrowaveViewY{-0.18, -0.08}, kMicrowaveViewZ{0.25, 0.33};
constexpr Range kMicrowaveFollow{0.3, 0.7};
// The pace of a demonstration (> 1 is slower) and the moves that carry the
// camera, in seconds at pace 1: the reach (the camera from its first view to
// its vantage point, both tasks), pick_place's lift (half way towards the
// place view) and carry (the rest).
constexpr Range kPace{0.85, 1.2};
constexpr double kReachS = 1.4, kLiftS = 0.9, kCarryS = 1.5;
// The viewpoint controller takes the cube as lifted this far above its rest
// (a cube tipped onto an edge rises 1 cm).
constexpr double kLiftedM = 0.015;

Vec3 pick_vantage(const Vec3& cube, const Vec3& goal, double azimuth, double distance, double height) {
  const Vec3 centre = 0.7 * cube + 0.3 * goal;
  return {centre.x() + distance * std::cos(azimuth), centre.y() + distance * std::sin(azimuth), height};
}

double min_jerk(double tau) {
  tau = std::clamp(tau, 0.0, 1.0);
  return tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);
}

Waypoint blend(const Waypoint& a, const Waypoint& b, double s) {
  return {a.p_m + s * (b.p_m - a.p_m), a.R_m * geometry::exp_so3(s * geometry::log_so3(a.R_m.transpose() * b.R_m)),
          a.gripper + s * (b.gripper - a.gripper), a.p_v + s * (b.p_v - a.p_v)};
}

Mat3 rot_z(double angle) { return geometry::exp_so3(Vec3(0, 0, angle)); }

double uniform(std::mt19937_64& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}
double uniform(std::mt19937_64& rng, Range range) { return uniform(rng, range.lo, range.hi); }

// A teleoperator's hesitation: sometimes a short pause at a waypoint.
void maybe_pause(Plan& plan, std::mt19937_64& rng) {
  if (uniform(rng, 0, 1) < 0.4) plan.pause(uniform(rng, 0.05, 0.25));
}

Mat3 small_tilt(std::mt19937_64& rng, double amount) {
  return geometry::exp_so3(Vec3(uniform(rng, -amount, amount), uniform(rng, -amount, amount), 0.0));
}

// Pick the cube from above (yaw matched to one of its faces), carry it over
// the goal, lower it and let go. The camera first looks: it leaves its parked
// pose for a survey point above the table's far end while the gripper waits,
// as an operator glances at the scene before reaching. Then it moves to a
// vantage point beside the cube and drifts towards the goal.
//
// The glance is what lets a camera-fed policy learn the task: without it the
// gripper sets off towards the cube while the camera still sees the floor, so
// the first action chunk cannot be inferred from the image, and later ones
// can be read off the arm's own motion (a copycat shortcut) instead of the
// image. The survey's place and length do not depend on the cube.
void plan_pick_place(Plan& plan, const ObjectState& o, std::mt19937_64& rng) {
  const Vec3 cube = o.point("cube"), goal = o.point("goal");
  const double speed = uniform(rng, kPace);
  double cube_yaw = 2 * std::atan2(o["cube.qz"], o["cube.qw"]);  // the cube only turns about z
  cube_yaw = std::remainder(cube_yaw, kPi / 2);  // the cube looks the same every quarter turn
  const Mat3 R_grasp = rot_z(cube_yaw + uniform(rng, -0.03, 0.03)) * small_tilt(rng, 0.08);
  const Mat3 R_place = rot_z(cube_yaw + uniform(rng, -0.3, 0.3)) * small_tilt(rng, 0.08);
  const Vec3 grasp = cube + Vec3(uniform(rng, -0.006, 0.006), uniform(rng, -0.006, 0.006), uniform(rng, -0.004, 0.002));
  const double pre_height = uniform(rng, 0.08, 0.13), lift_height = uniform(rng, 0.12, 0.18);
  const double azimuth = uniform(rng, kPickAzimuth), distance = uniform(rng, kPickDistance);
  const Vec3 view_pick = pick_vantage(cube, goal, azimuth, distance, uniform(rng, kPickHeight));
  const Vec3 view_place = view_pick + uniform(rng, kPickDrift) * Vec3(goal.x() - cube.x(), goal.y() - cube.y(), 0.0);
  const Vec3 place(goal.x() + uniform(rng, -0.004, 0.004), goal.y() + uniform(rng, -0.004, 0.004),
                   cube.z() + uniform(rng, 0.002, 0.008));

  const Waypoint start = plan.last();
  const Vec3 survey(kSurvey.x() + uniform(rng, -0.02, 0.02), kSurvey.y() + uniform(rng, -0.03, 0.03),
                    kSurvey.z() + uniform(rng, -0.02, 0.02));
  plan.move_to({start.p_m, start.R_m, start.gripper, survey}, uniform(rng, kSurveyS));
  plan.move_to({grasp + Vec3(0, 0, pre_height), R_grasp, kOpen, view_pick}, kReachS * speed);
  maybe_pause(plan, rng);
  plan.move_to({grasp, R_grasp, kOpen, view_pick}, 0.9 * speed);
  plan.move_to({grasp, R_grasp, 0.0, view_pick}, 0.45);
  plan.pause(uniform(rng, 0.1, 0.25));
  plan.move_to({Vec3(grasp.x(), grasp.y(), lift_height), R_grasp, 0.0, 0.5 * (view_pick + view_place)}, kLiftS * speed);
  plan.move_to({Vec3(place.x(), place.y(), lift_height), R_place, 0.0, view_place}, kCarryS * speed);
  maybe_pause(plan, rng);
  plan.move_to({place, R_place, 0.0, view_place}, 0.9 * speed);
  plan.move_to({place, R_place, kOpen, view_place}, 0.35, /*releases=*/true);
  plan.move_to({place + Vec3(0, 0, 0.1), R_place, kOpen, view_place}, 0.7 * speed);
}

// Take the door's bar handle from above, fingers closing across it, pull it
// round the hinge, let go and back off. The camera watches from above and
// behind the door's free edge, following the handle as it swings.
void plan_microwave(Plan& plan, const ObjectState& o, std::mt19937_64& rng) {
  const Vec3 hinge = o.point("hinge"), handle0 = o.point("handle");
  const double microwave_yaw = o["microwave.yaw"];
  const double speed = uniform(rng, kPace);
  const Mat3 tilt = small_tilt(rng, 0.06);
  // Fingers close along the door's outward normal: TCP y along it.
  const double finger_yaw = std::remainder(microwave_yaw + kPi / 2, 2 * kPi);
  const auto handle_at = [=](double angle) {  // the door turns about -z
    const Vec3 arm = handle0 - hinge;
    return Vec3(hinge.x() + std::cos(angle) * arm.x() + std::sin(angle) * arm.y(),
                hinge.y() - std::sin(angle) * arm.x() + std::cos(angle) * arm.y(), handle0.z());
  };
  // Mat3, not auto: an Eigen product of a temporary would dangle.
  const auto R_at = [=](double angle) -> Mat3 { return rot_z(finger_yaw - angle) * tilt; };
  const double open_to = uniform(rng, 0.75, 0.95);
  const Vec3 grip_offset(uniform(rng, -0.004, 0.004), uniform(rng, -0.01, 0.01), uniform(rng, -0.004, 0.004));
  const Vec3 view_start =
      handle0 + Vec3(uniform(rng, kMicrowaveViewX), uniform(rng, kMicrowaveViewY), uniform(rng, kMicrowaveViewZ));
  const Vec3 view_end = view_start + uniform(rng, kMicrowaveFollow) * (handle_at(open_to) - handle0);
  const double grasp_width = 0.05;

  plan.move_to({handle0 + grip_offset + Vec3(0, 0, uniform(rng, 0.07, 0.11)), R_at(0), grasp_width, view_start},
               kReachS * speed);
  maybe_pause(plan, rng);
  plan.move_to({handle0 + grip_offset, R_at(0), grasp_width, view_start}, 0.8 * speed);
  plan.move_to({handle0 + grip_offset, R_at(0), 0.0, view_start}, 0.45);
  plan.pause(uniform(rng, 0.1, 0.25));
  const double pull_s = uniform(rng, 2.0, 2.6) * speed;
  plan.add({pull_s, [=](double s) {
              const double angle = s * open_to;
              return Waypoint{handle_at(angle) + rot_z(-angle) * grip_offset, R_at(angle), 0.0,
                              view_start + s * (view_end - view_start)};
            }});
  const Vec3 end = handle_at(open_to) + rot_z(-open_to) * grip_offset;
  plan.move_to({end, R_at(open_to), grasp_width, view_end}, 0.3, /*releases=*/true);
  const Vec3 outward = rot_z(-open_to) * Vec3(-std::cos(microwave_yaw), -std::sin(microwave_yaw), 0.0);
  plan.move_to({end + 0.08 * outward + Vec3(0, 0, 0.05), R_at(open_to), grasp_width, view_end}, 0.6 * speed);
}

}  // namespace

void Plan::move_to(const Waypoint& to, double duration_s, bool releases) {
  const Waypoint from = last();
  segments_.push_back({duration_s, [from, to](double s) { return blend(from, to, s); }, releases});
}

void Plan::pause(double duration_s) {
  const Waypoint here = last();
  segments_.push_back({duration_s, [here](double) { return here; }});
}

Waypoint Plan::last() const { return segments_.empty() ? start_ : segments_.back().at(1.0); }

double Plan::duration() const {
  double total = 0;
  for (const Segment& s : segments_) total += s.duration_s;
  return total;
}

Waypoint Plan::at(double t) const {
  for (const Segment& s : segments_) {
    if (t <= s.duration_s) return s.at(min_jerk(t / s.duration_s));
    t -= s.duration_s;
  }
  return last();
}

Plan make_plan(const sim::World& world, std::mt19937_64& rng) {
  const robot::Kinematics k = robot::forward_kinematics(world.model(), world.command());
  Plan plan;
  plan.start_at({k.tcp.p_world, k.tcp.R_world, world.command()[robot::kGripper], k.camera.p_world});
  const ObjectState objects(world);
  switch (world.task_id()) {
    case sim::TaskId::pick_place:
    case sim::TaskId::occluded_pick: plan_pick_place(plan, objects, rng); break;
    case sim::TaskId::microwave: plan_microwave(plan, objects, rng); break;
  }
  return plan;
}

ObjectState::ObjectState(const sim::World& world) : labels_(world.object_labels()), values_(world.object_state()) {}

double ObjectState::operator[](const std::string& label) const {
  const auto found = std::find(labels_.begin(), labels_.end(), label);
  if (found == labels_.end()) {
    std::string names;
    for (const auto& l : labels_) names += (names.empty() ? "" : ", ") + l;
    throw std::out_of_range("the task's object state has no '" + label + "' (it has " + names + ")");
  }
  return values_[static_cast<size_t>(found - labels_.begin())];
}

Vec3 ObjectState::point(const std::string& name) const {
  return {(*this)[name + ".x"], (*this)[name + ".y"], (*this)[name + ".z"]};
}

Expert::Expert(const robot::RobotModel& model, Settings settings)
    : model_(&model), settings_(settings), solver_(model) {}

void Expert::begin(const sim::World& world, std::uint64_t seed) {
  if (&world.model() != model_) throw std::invalid_argument("the expert and the world have different robot models");
  std::mt19937_64 rng(seed ^ 0x9e3779b97f4a7c15ULL);  // its own stream, apart from the world's
  plan_ = make_plan(world, rng);
  command_ = world.command();
  step_ = 0;
  success_steps_ = 0;
  ik_failures_ = 0;
}

Config Expert::act(const sim::World& world) {
  ++step_;
  success_steps_ += world.success();  // the steps since success, for finished()'s tail
  const Waypoint w = plan_.at(step_ / sim::kControlHz);
  const ik::Result r = settings_.park_viewpoint ? solver_.solve_gripper_arm(w.p_m, w.R_m, command_)
                                                : solver_.solve(ik::LookAtTarget{w.p_m, w.R_m, w.p_v}, command_);
  ik_failures_ += r.status != ik::Status::converged;
  // Joint speed limit: leaving the parked camera pose is a fast but finite turn.
  Config next = robot::step_towards(command_, r.q, settings_.max_joint_speed / sim::kControlHz);
  next[robot::kGripper] = std::clamp(w.gripper, 0.0, model_->gripper_max_width);
  command_ = next;
  return command_;
}

ViewpointController::ViewpointController(const sim::World& world)
    : task_(world.task_id()), camera_at_reset_(robot::forward_kinematics(world.model(), world.command()).camera.p_world) {
  const ObjectState o(world);
  if (task_ == sim::TaskId::microwave) {
    object_at_reset_ = o.point("handle");
    vantage_ = object_at_reset_ + Vec3(kMicrowaveViewX.mid(), kMicrowaveViewY.mid(), kMicrowaveViewZ.mid());
  } else {
    object_at_reset_ = o.point("cube");
    const Vec3 goal = o.point("goal");
    vantage_ = pick_vantage(object_at_reset_, goal, kPickAzimuth.mid(), kPickDistance.mid(), kPickHeight.mid());
    place_view_ = vantage_ + kPickDrift.mid() * Vec3(goal.x() - object_at_reset_.x(), goal.y() - object_at_reset_.y(), 0.0);
  }
}

namespace {
// The camera's way along a plan's minimum-jerk move from a to b, t_s of duration_s in.
Vec3 along(const Vec3& a, const Vec3& b, double t_s, double duration_s) {
  return a + min_jerk(t_s / duration_s) * (b - a);
}
}  // namespace

Vec3 ViewpointController::camera_position(const sim::World& world, double t_s) {
  const ObjectState o(world);
  const double reach_s = kReachS * kPace.mid();
  if (task_ == sim::TaskId::microwave) {
    if (t_s < reach_s) return along(camera_at_reset_, vantage_, t_s, reach_s);
    return vantage_ + kMicrowaveFollow.mid() * (o.point("handle") - object_at_reset_);
  }
  const double survey_s = kSurveyS.mid();
  if (t_s < survey_s) return along(camera_at_reset_, kSurvey, t_s, survey_s);
  if (!lifted_at_s_ && o.point("cube").z() > object_at_reset_.z() + kLiftedM) lifted_at_s_ = t_s;
  if (!lifted_at_s_) return along(kSurvey, vantage_, t_s - survey_s, reach_s);
  // From where the reach had brought it when the cube rose (its end, unless
  // the policy lifted sooner than any demonstration).
  const Vec3 lifted_from = along(kSurvey, vantage_, *lifted_at_s_ - survey_s, reach_s);
  const Vec3 half_way = 0.5 * (vantage_ + place_view_);
  const double since_s = t_s - *lifted_at_s_, lift_s = kLiftS * kPace.mid(), carry_s = kCarryS * kPace.mid();
  if (since_s < lift_s) return along(lifted_from, half_way, since_s, lift_s);
  return along(half_way, place_view_, since_s - lift_s, carry_s);
}

Config ViewpointController::aim(const sim::World& world, ik::Solver& solver, const Config& q, double t_s) {
  const robot::Kinematics k = robot::forward_kinematics(solver.model(), q);
  const ik::Result r = solver.solve(ik::LookAtTarget{k.tcp.p_world, k.tcp.R_world, camera_position(world, t_s)}, q);
  Config aimed = q;
  const int view = robot::arm_offset(robot::Arm::viewpoint);
  aimed.segment<robot::kArmDofs>(view) = r.q.segment<robot::kArmDofs>(view);
  return aimed;
}

void record_observation(sim::World& world, data::Episode& episode) {
  episode.qpos.push_back(world.configuration());
  episode.object.push_back(world.object_state());
  if (episode.image_width > 0) {
    const sim::View camera = sim::parse_view(episode.camera);
    const sim::Image image = world.render(camera);
    episode.rgb.insert(episode.rgb.end(), image.rgb.begin(), image.rgb.end());
    episode.visible.push_back(world.visible_state(camera));
  }
}

data::Episode record_episode(sim::World& world, Expert& expert, std::uint64_t seed, bool record_images,
                             sim::View camera) {
  world.reset(seed);
  expert.begin(world, seed);
  data::Episode episode;
  episode.seed = seed;
  episode.camera = sim::view_name(camera);
  if (record_images) {
    episode.image_width = world.settings().image_width;
    episode.image_height = world.settings().image_height;
  }
  while (world.step_count() < world.episode_limit() && !expert.finished(world)) {
    record_observation(world, episode);
    const Config action = expert.act(world);
    episode.actions.push_back(action);
    world.step(action);
  }
  episode.success = world.success();
  return episode;
}

bool Expert::finished(const sim::World& world) const {
  const int tail_steps = static_cast<int>(std::lround(settings_.tail_s * sim::kControlHz));
  return step_ / sim::kControlHz > plan_.duration() + settings_.tail_s ||
         success_steps_ + static_cast<int>(world.success()) > tail_steps;
}

}  // namespace lookat::expert
