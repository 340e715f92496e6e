// microwave: open a microwave's hinged door by at least 0.5 rad. The microwave
// stands on the table facing the gripper arm, its pose randomised a little
// (position and yaw). The door is hinged on its left edge (seen from the
// robot) and has a horizontal bar handle near its free edge, standing off the
// door so that the gripper can take it from above.
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "sim/task.h"

namespace lookat::sim {
namespace {

constexpr double kDepth = 0.28, kWidth = 0.38, kHeight = 0.24, kWall = 0.01;
constexpr double kDoorHalfThickness = 0.006;
constexpr double kDoorGap = 0.001;
constexpr double kHandleStandoff = 0.05;  // bar axis in front of the door plane
constexpr double kHandleHeight = kHeight - 0.04;
constexpr double kHandleFromEdge = 0.07;  // bar centre from the door's free edge
constexpr double kOpenAngle = 0.5;
constexpr double kHandleHalfLength = 0.045, kHandleRadius = 0.008;
constexpr double kBarY = -kWidth + kHandleFromEdge;  // in the door's frame
constexpr double kCornerInset = 0.012;  // door corners on its face, off the edges

class Microwave final : public Task {
 public:
  std::string_view name() const override { return "microwave"; }
  TaskId id() const override { return TaskId::microwave; }

  robot::mjcf::SceneExtras scene() const override {
    std::ostringstream w;
    const auto box = [&](double x, double y, double z, double sx, double sy, double sz, const char* mat) {
      w << "<geom type=\"box\" pos=\"" << x << " " << y << " " << z << "\" size=\"" << sx << " " << sy << " " << sz
        << "\" material=\"" << mat << "\" contype=\"1\" conaffinity=\"1\"/>\n";
    };
    // Housing, open at its front (local -x).
    w << "<body name=\"microwave\" pos=\"0.15 0 0\">\n";
    box(0, 0, kWall / 2, kDepth / 2, kWidth / 2, kWall / 2, "mw_body");
    box(0, 0, kHeight - kWall / 2, kDepth / 2, kWidth / 2, kWall / 2, "mw_body");
    box(kDepth / 2 - kWall / 2, 0, kHeight / 2, kWall / 2, kWidth / 2, kHeight / 2, "mw_body");
    box(0, kWidth / 2 - kWall / 2, kHeight / 2, kDepth / 2, kWall / 2, kHeight / 2, "mw_body");
    box(0, -kWidth / 2 + kWall / 2, kHeight / 2, kDepth / 2, kWall / 2, kHeight / 2, "mw_body");
    box(0.02, 0, 0.02, kDepth / 2 - 0.04, kWidth / 2 - 0.03, 0.01, "mw_inside");
    // Door: hinged at the front edge of the +y wall; opening turns it outward.
    // Its hinge is stiff (damping, friction), as a real door's is: it moves
    // while pulled and stops soon after, so a knock does not fling it open.
    // It stands 1 mm proud of the housing: MuJoCo collides a jointed child with
    // its static parent, and a door flush with the walls was pushed open by
    // them at some placements (0.22 rad with the arms still; seed 1000015).
    w << "<body name=\"door\" pos=\"" << -kDepth / 2 - kDoorHalfThickness - kDoorGap << " " << kWidth / 2 << " 0\">\n"
      << "<joint name=\"door\" type=\"hinge\" axis=\"0 0 -1\" range=\"0 1.75\" damping=\"1.0\" "
         "frictionloss=\"0.2\" armature=\"0.01\"/>\n";
    box(0, -kWidth / 2, kHeight / 2, kDoorHalfThickness, kWidth / 2 - 0.002, kHeight / 2 - 0.002, "mw_door");
    box(-kDoorHalfThickness - 0.0005, -kWidth / 2 + 0.03, kHeight / 2, 0.0005, kWidth / 2 - 0.09,
        kHeight / 2 - 0.04, "mw_glass");
    for (double dy : {-0.035, 0.035}) {
      box(-kHandleStandoff / 2 - kDoorHalfThickness / 2, kBarY + dy, kHandleHeight, kHandleStandoff / 2, 0.006, 0.006,
          "mw_handle");
    }
    w << "<geom name=\"handle\" type=\"capsule\" fromto=\"" << -kHandleStandoff << " " << kBarY - kHandleHalfLength
      << " " << kHandleHeight << " " << -kHandleStandoff << " " << kBarY + kHandleHalfLength << " " << kHandleHeight
      << "\" size=\"" << kHandleRadius << "\" material=\"mw_handle\" contype=\"1\" conaffinity=\"1\" friction=\"1.5 0.02 0.001\"/>\n"
      << "<site name=\"handle\" pos=\"" << -kHandleStandoff << " " << kBarY << " " << kHandleHeight
      << "\" size=\"0.005\"/>\n"
      << "</body>\n</body>\n";
    return {"<material name=\"mw_body\" rgba=\"0.85 0.85 0.88 1\"/>\n<material name=\"mw_inside\" rgba=\"0.3 0.3 "
            "0.3 1\"/>\n<material name=\"mw_door\" rgba=\"0.2 0.2 0.22 1\"/>\n<material name=\"mw_glass\" "
            "rgba=\"0.1 0.15 0.2 1\"/>\n<material name=\"mw_handle\" rgba=\"0.9 0.6 0.1 1\"/>\n",
            w.str()};
  }

  void bind(const mjModel* m) override {
    body_ = require_id(m, mjOBJ_BODY, "microwave");
    door_ = require_id(m, mjOBJ_BODY, "door");
    door_qpos_ = m->jnt_qposadr[require_id(m, mjOBJ_JOINT, "door")];
    handle_ = require_id(m, mjOBJ_SITE, "handle");
    handle_geoms_ = {require_id(m, mjOBJ_GEOM, "handle")};
    door_geoms_ = body_geoms(m, door_);
  }

  robot::Config reset(mjModel* m, mjData* d, const robot::RobotModel& robot, std::mt19937_64& rng) const override {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const double yaw = (u(rng) - 0.5) * 0.4;
    m->body_pos[3 * body_] = 0.12 + 0.06 * u(rng);
    m->body_pos[3 * body_ + 1] = -0.06 + 0.12 * u(rng);
    m->body_pos[3 * body_ + 2] = 0.0;
    m->body_quat[4 * body_] = std::cos(yaw / 2);
    m->body_quat[4 * body_ + 1] = m->body_quat[4 * body_ + 2] = 0.0;
    m->body_quat[4 * body_ + 3] = std::sin(yaw / 2);
    d->qpos[door_qpos_] = 0.0;
    return initial_configuration(robot, rng);
  }

  bool success(const mjModel*, const mjData* d) const override { return d->qpos[door_qpos_] >= kOpenAngle; }

  std::vector<std::string> object_labels() const override {
    return {"door.angle", "hinge.x", "hinge.y", "hinge.z", "handle.x", "handle.y", "handle.z", "microwave.yaw"};
  }

  std::vector<double> object_state(const mjModel* m, const mjData* d) const override {
    const double* hinge = d->xpos + 3 * door_;
    const double* handle = d->site_xpos + 3 * handle_;
    const double* q = m->body_quat + 4 * body_;
    return {d->qpos[door_qpos_], hinge[0],  hinge[1],  hinge[2], handle[0], handle[1], handle[2],
            2 * std::atan2(q[3], q[0])};
  }

  void set_object_state(const mjModel*, mjData* d, const std::vector<double>& state) const override {
    if (state.size() != object_labels().size()) throw std::invalid_argument("microwave: wrong object state size");
    d->qpos[door_qpos_] = state[0];  // the microwave itself is a fixture
  }

  std::vector<int> target_geoms() const override { return handle_geoms_; }

  std::vector<Keypoint> keypoints(const mjModel*, const mjData* d) const override {
    const Eigen::Map<const Eigen::Vector3d> p_world_handle(d->site_xpos + 3 * handle_);
    const double bar_top = kHandleHeight + kHandleRadius;
    const double face = -kDoorHalfThickness;  // the door's outer face, in its frame
    return {{"handle.centre", p_world_handle, handle_geoms_, true},
            {"handle.end_free", point_on_body(d, door_, {-kHandleStandoff, kBarY - kHandleHalfLength, bar_top}),
             handle_geoms_, false},
            {"handle.end_hinge", point_on_body(d, door_, {-kHandleStandoff, kBarY + kHandleHalfLength, bar_top}),
             handle_geoms_, false},
            {"door.free_top", point_on_body(d, door_, {face, -kWidth + kCornerInset, kHeight - kCornerInset}),
             door_geoms_, false},
            {"door.free_bottom", point_on_body(d, door_, {face, -kWidth + kCornerInset, kCornerInset}), door_geoms_,
             false},
            {"door.hinge_top", point_on_body(d, door_, {face, -kCornerInset, kHeight - kCornerInset}), door_geoms_,
             false}};
  }

 private:
  int body_ = -1, door_ = -1, door_qpos_ = -1, handle_ = -1;
  std::vector<int> handle_geoms_, door_geoms_;
};

}  // namespace

std::unique_ptr<Task> make_microwave() { return std::make_unique<Microwave>(); }

}  // namespace lookat::sim
