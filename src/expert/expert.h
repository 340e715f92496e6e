// Scripted demonstrators that move the gripper *and* the camera the way a
// teleoperator would: a plan of timed segments (minimum-jerk between
// waypoints, an arc for the microwave door) with per-episode variation in
// offsets, speeds, pauses and approach angles. The camera position follows
// vantage points chosen to keep the cube, goal or handle in view; its
// orientation comes from the Look-At IK, which also turns every waypoint into
// the commanded C-space configuration (joint speed limited, as a real arm).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "data/episode.h"
#include "ik/ik_solver.h"
#include "sim/world.h"

namespace lookat::expert {

using robot::Config;
using robot::Mat3;
using robot::Vec3;

/// What the expert commands at one instant, in task space.
struct Waypoint {
  Vec3 p_m;        ///< TCP position
  Mat3 R_m;        ///< TCP orientation
  double gripper;  ///< width, m
  Vec3 p_v;        ///< camera position
};

/// A timed piece of the plan: `at(s)` for s in [0, 1] (already eased).
struct Segment {
  double duration_s;
  std::function<Waypoint(double s)> at;
  bool releases = false;  ///< the gripper lets go in this segment
};

class Plan {
 public:
  void add(Segment segment) { segments_.push_back(std::move(segment)); }
  /// A minimum-jerk move from the last waypoint to `to` (or from `from` first).
  void move_to(const Waypoint& to, double duration_s, bool releases = false);
  void pause(double duration_s);
  Waypoint at(double t) const;
  Waypoint last() const;
  double duration() const;
  void start_at(const Waypoint& start) { start_ = start; }

 private:
  Waypoint start_{};
  std::vector<Segment> segments_;
};

/// The plan for one episode of a task, from the world just after reset.
Plan make_plan(const sim::World& world, std::mt19937_64& rng);

/// A task's object state read by label (sim::World::object_labels), so that a
/// change of its layout is an error naming the label, not a silent misreading.
class ObjectState {
 public:
  explicit ObjectState(const sim::World& world);
  /// \brief Throws std::out_of_range naming the label and the labels there are.
  double operator[](const std::string& label) const;
  /// \brief The point "<name>.x", "<name>.y", "<name>.z".
  Vec3 point(const std::string& name) const;

 private:
  std::vector<std::string> labels_;
  std::vector<double> values_;
};

struct Settings {
  double max_joint_speed = 2.0;  ///< rad/s (and m/s for the rails, scaled by 0.25)
  double tail_s = 0.1;           ///< keep recording this long after success
  /// The viewpoint arm stays parked where reset put it and only the gripper
  /// arm moves (its IK alone): demonstrations for a camera that does not ride
  /// on the viewpoint arm (the fixed-camera baselines).
  bool park_viewpoint = false;
};

class Expert {
 public:
  /// \brief An expert for worlds of this robot (it keeps a reference).
  explicit Expert(const robot::RobotModel& model, Settings settings = {});
  /// \brief Plans the episode for a freshly reset world; rng seeds the variation.
  void begin(const sim::World& world, std::uint64_t seed);
  /// \brief The commanded configuration for the next control step.
  Config act(const sim::World& world);
  /// \brief The demonstration should end: the plan has run out, or the task
  /// has succeeded Settings::tail_s ago (the world as act() last saw it, stepped once).
  bool finished(const sim::World& world) const;
  int ik_failures() const { return ik_failures_; }
  const Settings& settings() const { return settings_; }

 private:
  const robot::RobotModel* model_;
  Settings settings_;
  ik::Solver solver_;
  Plan plan_;
  Config command_;
  int step_ = 0;
  int success_steps_ = 0;  ///< act() calls that found the task done
  int ik_failures_ = 0;
};

/// The expert's viewpoint rule as a controller of a live world, for a rollout
/// whose camera the policy does not move (lookat eval --viewpoint expert). The
/// expert plans its camera from the seed; this applies the same rule, at the
/// middle of each range the plan draws from, to where the objects are now,
/// moving the camera along the plan's minimum-jerk moves at its mean pace:
/// - pick_place (and occluded_pick): from its parked pose to the survey point
///   above the table's far end (the plan's mean survey time), then over the
///   reach to the vantage point beside the cube towards the goal (as the cube
///   lay at reset); it stays there until the cube has been lifted, then moves,
///   as the expert's camera does over the lift and the carry, to the place
///   view: the vantage point moved by the plan's mean drift of the way from
///   the cube's start to the goal;
/// - microwave: over the reach to the vantage point above and behind the
///   door's free edge, then following the handle by the plan's mean share of
///   its way.
/// The camera looks at the TCP (Look-At IK), as in the demonstrations. The
/// rule keeps its phase (whether the cube has risen) from call to call: one
/// controller per episode, asked in time order.
class ViewpointController {
 public:
  /// \brief For the episode of a world just reset.
  explicit ViewpointController(const sim::World& world);
  /// \brief Where the camera should be t_s seconds after reset, the objects as they are in `world`.
  Vec3 camera_position(const sim::World& world, double t_s);
  /// \brief q with its viewpoint arm aimed from camera_position at t_s at the
  /// TCP of q (Look-At IK, warm-started from q); the gripper arm's joints are q's.
  Config aim(const sim::World& world, ik::Solver& solver, const Config& q, double t_s);

 private:
  sim::TaskId task_;
  Vec3 camera_at_reset_;
  Vec3 object_at_reset_;  ///< the cube (pick_place) or the handle (microwave)
  Vec3 vantage_;          ///< the camera's point before the object moves
  Vec3 place_view_;       ///< pick_place: the camera's point over the place
  std::optional<double> lifted_at_s_;  ///< pick_place: when the cube was first seen lifted
};

/// \brief Appends what the world shows now to an episode: the measured
/// configuration and object state, and, when the episode has an image size,
/// the image and visible keypoints of its camera (data::Episode::camera).
void record_observation(sim::World& world, data::Episode& episode);

/// \brief Resets the world with seed and records the expert until the task
/// succeeds (plus Settings::tail_s), the plan runs out or the episode limit is
/// reached. Images and the visible keypoints, from `camera`, only when record_images.
data::Episode record_episode(sim::World& world, Expert& expert, std::uint64_t seed, bool record_images,
                             sim::View camera = sim::View::ego);

}  // namespace lookat::expert
