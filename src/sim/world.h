// The simulated world: the robot scene plus one task, in MuJoCo. Control runs
// at 50 Hz: each step() holds the commanded configuration for 10 physics steps
// of 2 ms, the servo targets ramping linearly from the previous command, with
// the arms' gravity compensated as the real arms' controllers do. Images come
// from headless offscreen rendering (EGL, else OSMesa), created on first use.
//
// One World per thread: it owns its MuJoCo model, data and GL context.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "robot/robot_model.h"
#include "sim/image.h"

namespace lookat::sim {

/// The scene's cameras: ego rides on the viewpoint arm, wrist on the gripper's
/// hand; overview (in front of the table, looking over it) and top (straight
/// above it) are fixed.
enum class View { ego, wrist, overview, top };

/// \brief The name users type: "ego", "wrist", "static:overview", "static:top".
std::string view_name(View view);
/// \brief Reads a view_name() (a fixed camera's bare name too); throws
/// std::invalid_argument naming the choices.
View parse_view(std::string_view name);
/// \brief Every view_name(), for help texts.
const std::vector<std::string>& view_names();

struct WorldSettings {
  int image_width = 96;   ///< ego and overview images (paper: 256 x 192)
  int image_height = 96;
  bool shadows = false;   ///< ~8x slower to render on a CPU
};

/// The largest seed: every seed is written into JSON (summaries, run.json),
/// whose readers in JavaScript and many other languages hold integers exactly
/// only up to 2^53 - 1.
inline constexpr std::uint64_t kMaxSeed = (1ULL << 53) - 1;

/// The segmentation the visible observation is read from is this many pixels
/// square, whatever the ego image's size: its features do not depend on it.
inline constexpr int kVisibleViewSize = 96;

inline constexpr int kSubsteps = 10;            ///< physics steps per control step
inline constexpr double kControlHz = 50.0;      ///< control steps per second

/// A frame counts as showing the task's target when at least this fraction of
/// its pixels in the image is visible (World::target_visible_fraction).
inline constexpr double kTargetInViewFraction = 0.2;

/// How well a camera showed the task's target over one episode.
struct TargetInView {
  int frames = 0;
  int frames_in_view = 0;           ///< frames at or above kTargetInViewFraction
  double mean_fraction = 0;         ///< the per-frame fractions' mean
  bool first_frame_in_view = false;
  double in_view_share() const { return frames ? static_cast<double>(frames_in_view) / frames : 0.0; }
};
/// \brief Summarises per-frame World::target_visible_fraction values.
TargetInView summarise_target_in_view(const std::vector<double>& fractions);

/// The tasks, for code that acts differently per task (the expert's plans).
enum class TaskId { pick_place, microwave, occluded_pick };

/// The task names users type: pick_place, microwave, occluded_pick.
const std::vector<std::string>& task_names();

class World {
 public:
  /// \brief Throws std::invalid_argument for an unknown task or a bad image
  /// size. The world keeps a reference to `model`.
  World(const std::string& task, const robot::RobotModel& model, WorldSettings settings = {});
  ~World();
  World(World&&) noexcept;
  World& operator=(World&&) noexcept;

  TaskId task_id() const;
  const robot::RobotModel& model() const;
  int episode_limit() const;                     ///< control steps
  std::vector<std::string> object_labels() const;
  const WorldSettings& settings() const;

  /// \brief Starts an episode: the same seed gives the same state, bit for bit.
  void reset(std::uint64_t seed);
  /// \brief One control step towards the commanded configuration (clamped to the limits).
  void step(const robot::Config& target);

  robot::Config configuration() const;           ///< c, measured
  robot::Config command() const;                 ///< the last commanded c
  std::vector<double> object_state() const;      ///< layout: object_labels()
  bool success() const;
  /// \brief The visible observation's column labels (4 a keypoint: u, v,
  /// depth, visible); sim/visibility.h says what they hold.
  std::vector<std::string> visible_labels() const;
  /// \brief What a camera (the ego one unless told) sees of the task's
  /// keypoints now (renders a segmentation; throws if no GL exists). Layout:
  /// visible_labels().
  std::vector<double> visible_state(View view = View::ego);
  int step_count() const;                        ///< control steps since reset

  /// \brief Puts the robot at c and the task's movable objects at a recorded
  /// object state (layout: object_labels()), without stepping the physics; what
  /// the state does not hold (fixtures placed by reset) stays as it is, so call
  /// it after reset() with the episode's seed. For replaying a recording.
  void set_pose(const robot::Config& c, const std::vector<double>& object_state);
  /// \brief The share of the task's target object (the cube, the handle) that
  /// `view` sees now: its visible pixels over the pixels it would cover in the
  /// image with nothing else in the scene; 0 when it is wholly outside the
  /// image. Renders two segmentations (throws if no GL exists).
  double target_visible_fraction(View view);

  /// \brief Renders a view at the settings' image size (throws if no GL exists).
  Image render(View view);
  Image render(View view, int width, int height);
  /// \brief "egl" or "osmesa" once rendering has started, else "".
  std::string_view gl_backend() const;

  /// \brief The MJCF of this world's scene.
  const std::string& scene_xml() const;

 private:
  friend struct WorldInternals;  // sim/world_internals.h: the viewer draws the same model
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lookat::sim
