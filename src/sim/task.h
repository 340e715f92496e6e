// A task: its objects (MJCF spliced into the robot scene), the randomisation
// of a reset, the object state it reports and its success check. Internal to
// sim (it sees MuJoCo); other modules use World.
#pragma once

#include <mujoco/mujoco.h>

#include <memory>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "robot/mjcf.h"
#include "robot/robot_model.h"
#include "sim/visibility.h"
#include "sim/world.h"

namespace lookat::sim {

class Task {
 public:
  virtual ~Task() = default;
  virtual std::string_view name() const = 0;
  virtual TaskId id() const = 0;
  virtual robot::mjcf::SceneExtras scene() const = 0;
  /// \brief Looks up the task's bodies and joints in the compiled model.
  virtual void bind(const mjModel* m) = 0;
  /// \brief Places the objects for a new episode (qpos, mocap, static body
  /// poses); returns the robot's initial configuration. Uses only rng for
  /// randomness.
  virtual robot::Config reset(mjModel* m, mjData* d, const robot::RobotModel& robot, std::mt19937_64& rng) const = 0;
  virtual bool success(const mjModel* m, const mjData* d) const = 0;
  virtual std::vector<std::string> object_labels() const = 0;
  virtual std::vector<double> object_state(const mjModel* m, const mjData* d) const = 0;
  /// \brief Moves the movable objects to a state object_state() returned
  /// (for replays); fixtures are left where reset placed them.
  virtual void set_object_state(const mjModel* m, mjData* d, const std::vector<double>& state) const = 0;
  /// \brief The geoms of the object the task is about (the cube, the handle):
  /// what World::target_visible_fraction measures.
  virtual std::vector<int> target_geoms() const = 0;
  /// \brief The points of the task's objects that the visible observation
  /// reports, where they are now; the same names in every state.
  virtual std::vector<Keypoint> keypoints(const mjModel* m, const mjData* d) const = 0;
  /// Control steps (18 s): docs/guide.md "Simulation, tasks and experts" gives each
  /// task's reason.
  virtual int episode_limit() const { return 900; }
};

std::unique_ptr<Task> make_pick_place();
std::unique_ptr<Task> make_microwave();
std::unique_ptr<Task> make_occluded_pick();

// Helpers shared by the tasks.
int require_id(const mjModel* m, mjtObj type, const std::string& name);
/// Home pose with small noise on both arms, and the camera arm turned away
/// from the table so that the camera does not yet see the task.
robot::Config initial_configuration(const robot::RobotModel& model, std::mt19937_64& rng);
/// The geoms of one body.
std::vector<int> body_geoms(const mjModel* m, int body);
/// A point given in a body's frame, in the world frame.
Eigen::Vector3d point_on_body(const mjData* d, int body, const Eigen::Vector3d& p_body);
/// True when geom `a`'s body and any geom of body `b` touch.
bool bodies_touch(const mjModel* m, const mjData* d, int body_a, int body_b);

}  // namespace lookat::sim
