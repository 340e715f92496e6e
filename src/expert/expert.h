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
  /// Time at which the first releasing segment ends (infinity if none).
  double release_time() const;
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
