// pick_place: a green 5 cm cube and a red goal marker on the table. The cube
// starts uniformly within 15 cm of the goal (at least 5 cm from it). Success:
// the cube rests on the goal (centre within 3 cm in the plane, on the table)
// and the gripper has let go of it.
//
// occluded_pick: the same cube, goal and success, both behind a 16 cm high
// screen that stands across the table between them and the overview camera.
// From the overview the screen hides them; a camera that looks from above or
// from behind it sees them. The screen's place and turn, and the cube and goal
// along and behind it, are drawn each episode (docs/guide.md "Simulation, tasks and
// experts" gives the numbers and the visibility they were chosen for).
#include <cmath>
#include <algorithm>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include "sim/task.h"

namespace lookat::sim {
namespace {

constexpr double kCubeHalf = 0.025;
constexpr double kGoalRadius = 0.03;  // success radius and marker size
constexpr double kGoalHalfHeight = 0.0005;
constexpr double kStartRadius = 0.15;
constexpr double kCornerInset = 0.005;  // keeps the top corners on the face, off its edges
// occluded_pick's screen (half sizes) and where the cube and goal stand behind it.
constexpr double kScreenHalfLength = 0.25, kScreenHalfThickness = 0.006, kScreenHalfHeight = 0.08;
// Behind the screen's face by this much: near enough that the overview's line
// of sight to the cube's top passes below the screen's top edge, far enough
// that an open finger clears the screen.
constexpr double kBehindMin = 0.09, kBehindMax = 0.15;
constexpr double kAlongMax = kScreenHalfLength - 0.08;  // cube and goal stay well inside the screen's length

class PickPlace final : public Task {
 public:
  explicit PickPlace(bool screened) : screened_(screened) {}
  std::string_view name() const override { return screened_ ? "occluded_pick" : "pick_place"; }
  TaskId id() const override { return screened_ ? TaskId::occluded_pick : TaskId::pick_place; }

  robot::mjcf::SceneExtras scene() const override {
    // The sizes from the constants the success check and keypoints use.
    std::ostringstream objects;
    objects << "<body name=\"cube\" pos=\"0 0 " << kCubeHalf << "\"><freejoint name=\"cube\"/>"
            << "<geom name=\"cube\" type=\"box\" size=\"" << kCubeHalf << " " << kCubeHalf << " " << kCubeHalf
            << "\" material=\"cube\" mass=\"0.08\" contype=\"1\" conaffinity=\"1\" condim=\"4\" "
            << "friction=\"1.2 0.02 0.001\"/></body>\n"
            << "<body name=\"goal\" mocap=\"true\" pos=\"0 0 " << kGoalHalfHeight << "\"><geom type=\"cylinder\" size=\""
            << kGoalRadius << " " << kGoalHalfHeight << "\" material=\"goal\" contype=\"0\" conaffinity=\"0\"/></body>\n";
    robot::mjcf::SceneExtras extras{
        "<material name=\"cube\" rgba=\"0.15 0.75 0.2 1\"/>\n<material name=\"goal\" rgba=\"0.85 0.1 0.1 1\"/>\n",
        objects.str()};
    if (screened_) {
      std::ostringstream screen;
      screen << "<body name=\"screen\" mocap=\"true\" pos=\"0 0 " << kScreenHalfHeight << "\"><geom name=\"screen\" "
             << "type=\"box\" size=\"" << kScreenHalfLength << " " << kScreenHalfThickness << " " << kScreenHalfHeight
             << "\" material=\"screen\" contype=\"1\" conaffinity=\"1\"/></body>\n";
      extras.assets += "<material name=\"screen\" rgba=\"0.35 0.45 0.6 1\"/>\n";
      extras.worldbody += screen.str();
    }
    return extras;
  }

  void bind(const mjModel* m) override {
    cube_ = require_id(m, mjOBJ_BODY, "cube");
    goal_ = require_id(m, mjOBJ_BODY, "goal");
    cube_qpos_ = m->jnt_qposadr[require_id(m, mjOBJ_JOINT, "cube")];
    cube_geoms_ = body_geoms(m, cube_);
    goal_geoms_ = body_geoms(m, goal_);
    fingers_[0] = require_id(m, mjOBJ_BODY, "finger_left");
    fingers_[1] = require_id(m, mjOBJ_BODY, "finger_right");
    if (screened_) screen_ = require_id(m, mjOBJ_BODY, "screen");
  }

  robot::Config reset(mjModel* m, mjData* d, const robot::RobotModel& robot, std::mt19937_64& rng) const override {
    if (screened_) {
      place_behind_screen(m, d, rng);
    } else {
      place_in_the_open(m, d, rng);
    }
    return initial_configuration(robot, rng);
  }

  bool success(const mjModel* m, const mjData* d) const override {
    const double* cube = d->xpos + 3 * cube_;
    const double* goal = d->mocap_pos + 3 * m->body_mocapid[goal_];
    const bool on_goal = std::hypot(cube[0] - goal[0], cube[1] - goal[1]) < kGoalRadius;
    const bool on_table = cube[2] < kCubeHalf + 0.01;
    const bool released = !bodies_touch(m, d, cube_, fingers_[0]) && !bodies_touch(m, d, cube_, fingers_[1]);
    return on_goal && on_table && released;
  }

  std::vector<std::string> object_labels() const override {
    std::vector<std::string> labels = {"cube.x",  "cube.y",  "cube.z", "cube.qw", "cube.qx",
                                       "cube.qy", "cube.qz", "goal.x", "goal.y",  "goal.z"};
    if (screened_) labels.insert(labels.end(), {"screen.x", "screen.y", "screen.yaw"});
    return labels;
  }

  std::vector<double> object_state(const mjModel* m, const mjData* d) const override {
    const double* q = d->qpos + cube_qpos_;
    const double* goal = d->mocap_pos + 3 * m->body_mocapid[goal_];
    std::vector<double> state = {q[0], q[1], q[2], q[3], q[4], q[5], q[6], goal[0], goal[1], goal[2]};
    if (screened_) {
      const int mocap = m->body_mocapid[screen_];
      const double* p = d->mocap_pos + 3 * mocap;
      const double* quat = d->mocap_quat + 4 * mocap;
      state.insert(state.end(), {p[0], p[1], 2 * std::atan2(quat[3], quat[0])});
    }
    return state;
  }

  void set_object_state(const mjModel*, mjData* d, const std::vector<double>& state) const override {
    if (state.size() != object_labels().size()) throw std::invalid_argument("pick_place: wrong object state size");
    std::copy(state.begin(), state.begin() + 7, d->qpos + cube_qpos_);  // the goal and screen are fixtures
  }

  std::vector<int> target_geoms() const override { return cube_geoms_; }

  std::vector<Keypoint> keypoints(const mjModel*, const mjData* d) const override {
    std::vector<Keypoint> points{{"cube.centre", point_on_body(d, cube_, Eigen::Vector3d::Zero()), cube_geoms_, true}};
    const double c = kCubeHalf - kCornerInset;
    for (const auto& [name, x, y] : {std::tuple{"cube.corner_pp", c, c}, {"cube.corner_pm", c, -c},
                                     {"cube.corner_mp", -c, c}, {"cube.corner_mm", -c, -c}}) {
      points.push_back({name, point_on_body(d, cube_, {x, y, kCubeHalf}), cube_geoms_, false});
    }
    points.push_back({"goal.centre", point_on_body(d, goal_, {0, 0, kGoalHalfHeight}), goal_geoms_, false});
    return points;
  }

 private:
  void place_in_the_open(mjModel* m, mjData* d, std::mt19937_64& rng) const {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const double goal_x = -0.12 + 0.18 * u(rng);
    const double goal_y = -0.12 + 0.24 * u(rng);
    double cube_x, cube_y;
    do {  // uniform in the disk, not on the goal, on the reachable part of the table
      const double r = kStartRadius * std::sqrt(u(rng));
      const double a = 2 * std::numbers::pi * u(rng);
      cube_x = goal_x + r * std::cos(a);
      cube_y = goal_y + r * std::sin(a);
    } while (std::hypot(cube_x - goal_x, cube_y - goal_y) < 0.05 || cube_x < -0.22 || cube_x > 0.12 ||
             std::abs(cube_y) > 0.25);
    const double yaw = (u(rng) - 0.5) * std::numbers::pi / 2;
    const int mocap = m->body_mocapid[goal_];
    d->mocap_pos[3 * mocap] = goal_x;
    d->mocap_pos[3 * mocap + 1] = goal_y;
    double* q = d->qpos + cube_qpos_;
    q[0] = cube_x;
    q[1] = cube_y;
    q[2] = kCubeHalf;
    q[3] = std::cos(yaw / 2);
    q[4] = q[5] = 0.0;
    q[6] = std::sin(yaw / 2);
  }

  // The screen first, then the goal and the cube behind it, along the screen
  // and at kBehindMin..kBehindMax from its face, on the reachable part of the
  // table and at least 8 cm apart.
  void place_behind_screen(mjModel* m, mjData* d, std::mt19937_64& rng) const {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const double screen_x = -0.08 + 0.06 * u(rng), screen_y = -0.14 + 0.12 * u(rng);
    const double screen_yaw = (u(rng) - 0.5) * 0.24;
    const Eigen::Vector2d along(std::cos(screen_yaw), std::sin(screen_yaw)), behind(-along.y(), along.x());
    const Eigen::Vector2d back_face = Eigen::Vector2d(screen_x, screen_y) + kScreenHalfThickness * behind;
    const auto draw = [&] {
      Eigen::Vector2d p;
      do {
        p = back_face + (2 * u(rng) - 1) * kAlongMax * along + (kBehindMin + (kBehindMax - kBehindMin) * u(rng)) * behind;
      } while (p.x() < -0.22 || p.x() > 0.12);
      return p;
    };
    const Eigen::Vector2d goal = draw();
    Eigen::Vector2d cube;
    do cube = draw();
    while ((cube - goal).norm() < 0.08);
    const double yaw = (u(rng) - 0.5) * std::numbers::pi / 2;
    const int screen_mocap = m->body_mocapid[screen_];
    d->mocap_pos[3 * screen_mocap] = screen_x;
    d->mocap_pos[3 * screen_mocap + 1] = screen_y;
    d->mocap_quat[4 * screen_mocap] = std::cos(screen_yaw / 2);
    d->mocap_quat[4 * screen_mocap + 3] = std::sin(screen_yaw / 2);
    const int goal_mocap = m->body_mocapid[goal_];
    d->mocap_pos[3 * goal_mocap] = goal.x();
    d->mocap_pos[3 * goal_mocap + 1] = goal.y();
    double* q = d->qpos + cube_qpos_;
    q[0] = cube.x();
    q[1] = cube.y();
    q[2] = kCubeHalf;
    q[3] = std::cos(yaw / 2);
    q[4] = q[5] = 0.0;
    q[6] = std::sin(yaw / 2);
  }

  bool screened_;
  int cube_ = -1, goal_ = -1, cube_qpos_ = -1, screen_ = -1;
  std::vector<int> cube_geoms_, goal_geoms_;
  int fingers_[2] = {-1, -1};
};

}  // namespace

std::unique_ptr<Task> make_pick_place() { return std::make_unique<PickPlace>(false); }
std::unique_ptr<Task> make_occluded_pick() { return std::make_unique<PickPlace>(true); }

}  // namespace lookat::sim
