// pick_place: a green 5 cm cube and a red goal marker on the table. The cube
// starts uniformly within 15 cm of the goal (at least 5 cm from it). Success:
// the cube rests on the goal (centre within 3 cm in the plane, on the table)
// and the gripper has let go of it.
#include <cmath>
#include <numbers>
#include <tuple>

#include "sim/task.h"

namespace lookat::sim {
namespace {

constexpr double kCubeHalf = 0.025;
constexpr double kGoalRadius = 0.03;  // success radius and marker size
constexpr double kGoalHalfHeight = 0.0005;
constexpr double kStartRadius = 0.15;
constexpr double kCornerInset = 0.005;  // keeps the top corners on the face, off its edges

class PickPlace final : public Task {
 public:
  std::string_view name() const override { return "pick_place"; }
  TaskId id() const override { return TaskId::pick_place; }

  robot::mjcf::SceneExtras scene() const override {
    return {"<material name=\"cube\" rgba=\"0.15 0.75 0.2 1\"/>\n<material name=\"goal\" rgba=\"0.85 0.1 0.1 1\"/>\n",
            "<body name=\"cube\" pos=\"0 0 0.025\"><freejoint name=\"cube\"/>"
            "<geom name=\"cube\" type=\"box\" size=\"0.025 0.025 0.025\" material=\"cube\" mass=\"0.08\" "
            "contype=\"1\" conaffinity=\"1\" condim=\"4\" friction=\"1.2 0.02 0.001\"/></body>\n"
            "<body name=\"goal\" mocap=\"true\" pos=\"0 0 0.0005\"><geom type=\"cylinder\" size=\"0.03 0.0005\" "
            "material=\"goal\" contype=\"0\" conaffinity=\"0\"/></body>\n"};
  }

  void bind(const mjModel* m) override {
    cube_ = require_id(m, mjOBJ_BODY, "cube");
    goal_ = require_id(m, mjOBJ_BODY, "goal");
    cube_qpos_ = m->jnt_qposadr[require_id(m, mjOBJ_JOINT, "cube")];
    cube_geoms_ = body_geoms(m, cube_);
    goal_geoms_ = body_geoms(m, goal_);
    fingers_[0] = require_id(m, mjOBJ_BODY, "finger_left");
    fingers_[1] = require_id(m, mjOBJ_BODY, "finger_right");
  }

  robot::Config reset(mjModel* m, mjData* d, const robot::RobotModel& robot, std::mt19937_64& rng) const override {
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
    return {"cube.x", "cube.y", "cube.z", "cube.qw", "cube.qx", "cube.qy", "cube.qz", "goal.x", "goal.y", "goal.z"};
  }

  std::vector<double> object_state(const mjModel* m, const mjData* d) const override {
    const double* q = d->qpos + cube_qpos_;
    const double* goal = d->mocap_pos + 3 * m->body_mocapid[goal_];
    return {q[0], q[1], q[2], q[3], q[4], q[5], q[6], goal[0], goal[1], goal[2]};
  }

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
  int cube_ = -1, goal_ = -1, cube_qpos_ = -1;
  std::vector<int> cube_geoms_, goal_geoms_;
  int fingers_[2] = {-1, -1};
};

}  // namespace

std::unique_ptr<Task> make_pick_place() { return std::make_unique<PickPlace>(); }

}  // namespace lookat::sim
