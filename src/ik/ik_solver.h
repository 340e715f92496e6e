// End-Effector IK and Look-At IK (paper §IV), solved with NLopt's LD_SLSQP over
// the 16 rail and arm joints within their limits, with analytic gradients and a
// warm start from the current configuration. The gripper passes through.
//
// With FK(c) = (p_m, R_m, p_v, R_v) (TCP and camera, robot/kinematics.h) and
// d(R1, R2) the quaternion displacement distance (geometry/rotation.h):
//
//   EE IK:      J_E = w_pm ||p_m - p_m*||^2 + w_Rm d(R_m, R_m*)
//                   + w_pv ||p_v - p_v*||^2 + w_Rv d(R_v, R_v*)
//
//   Look-At IK: J_L = w_pm ||p_m - p_m*||^2 + w_Rm d(R_m, R_m*)
//                   + w_pv ||p_v - p_v*||^2 + w_vo J_vo + w_vs J_vs
//     p_t  = p_m + offset                         (visual target)
//     p_f  = p_v + delta w_z                      (delta = 999)
//     J_vo = || proj_line(p_t, p_v, p_f) - p_t ||^2,
//            proj_line(p, a, b) = a + clamp((p - a).(b - a) / |b - a|^2, 0, 1) (b - a)
//     J_vs = (w_y . [0, 0, 1])^2
//   where w_y, w_z are the camera's y (image right) and z (optical) axes.
//
// Two formulations (Settings::formulation). weighted, the paper's: the arms are solved one
// after the other and, where that misses, both together on J, which then trades
// TCP error for the look-at terms. tcp_constrained: the TCP pose is a
// constraint, the camera's terms the objective. The TCP depends on the gripper
// arm's joints alone and the camera's terms on the viewpoint arm's (given the
// TCP), so this is a lexicographic solve: the gripper arm to the TCP pose, then
// the viewpoint arm with the TCP held, each by Levenberg-Marquardt steps on its
// residuals, SLSQP where those stall, and restarts of that arm alone.
#pragma once

#include <chrono>
#include <memory>
#include <string_view>

#include "robot/kinematics.h"

namespace lookat::ik {

using robot::Config;
using robot::Mat3;
using robot::Vec3;
using SolveVector = Eigen::Matrix<double, robot::kSolveDim, 1>;  ///< c[0..15]

/// converged: within every tolerance. not_converged: the weighted formulation's
/// miss. The tcp_constrained formulation says which part missed: tcp_unreachable (the TCP
/// pose, the constraint; the camera then looks at the TCP reached),
/// camera_unreachable (the TCP is held, the camera's terms are not met), or
/// camera_at_target (p_v* is the visual target itself: no view direction).
enum class Status { converged, not_converged, invalid_input, tcp_unreachable, camera_unreachable, camera_at_target };
std::string_view status_name(Status status);

enum class Gradients { analytic, finite_difference };

enum class Formulation { weighted, tcp_constrained };
std::string_view formulation_name(Formulation formulation);
/// The formulation of a name ("weighted", "tcp_constrained"); throws std::invalid_argument naming both.
Formulation formulation_from_name(std::string_view name);

/// Weights of the objective terms. The release used 0.5 for the viewpoint terms.
struct Weights {
  double p_m = 1.0;
  double R_m = 1.0;
  double p_v = 1.0;
  double R_v = 1.0;      ///< EE IK only
  double lookat = 0.5;   ///< J_vo, Look-At IK only
  double upright = 0.5;  ///< J_vs, Look-At IK only
};

struct Settings {
  Formulation formulation = Formulation::weighted;  ///< what the study used; see the top of this file
  Weights weights;
  Vec3 lookat_offset = Vec3::Zero();  ///< p_t - p_m, world frame
  double delta = 999.0;               ///< distance of p_f along the optical axis
  Gradients gradients = Gradients::analytic;
  int max_evaluations = 400;          ///< objective evaluations per solve
  double stop_cost = 1e-10;           ///< stop as soon as J falls below this (1e-5 m, 2e-5 rad)
  double xtol_rel = 1e-10;            ///< and on a relative step this small
  // A solve is "converged" when every residual is within these.
  double tol_pos_m = 1e-4;            ///< the TCP's position
  double tol_rot_rad = 1e-3;
  double tol_camera_pos_m = 1e-4;     ///< the camera's position
  double tol_lookat_m = 1e-3;
  double tol_upright = 1e-3;          ///< |w_y . z|
  double tol_view_rad = 3.14159265358979;  ///< Errors::view_angle (by default any: tol_lookat_m governs)
  /// When the warm-started solve misses the tolerances: this many more solves
  /// from other starts (TRAC-IK style), the best kept (the first that
  /// converges, else the lowest cost). Restart k starts from the warm start
  /// with the viewpoint arm's joints drawn uniformly within their limits, and
  /// every second one the gripper arm's too, from a generator seeded by k
  /// alone: the same inputs give the same answer on any machine. A budget
  /// in solves, not time, so results do not depend on the machine's load.
  /// 0 (the default) inside spaces::decode and the expert, where a far
  /// solution would be a joint jump; lookat ik and bench ik use
  /// kInteractiveRestarts.
  int restarts = 0;
  /// Restarts stop once a solve has run this long (0: no limit). A budget in
  /// time makes the answer depend on the machine's load: for benchmarks that
  /// follow TRAC-IK's protocol (a 5 ms cap), not for data or evaluations.
  double time_limit_us = 0;
};

/// The restart budget of lookat ik and bench ik.
inline constexpr int kInteractiveRestarts = 32;

struct EeTarget {
  Vec3 p_m;
  Mat3 R_m;
  Vec3 p_v;
  Mat3 R_v;
};

struct LookAtTarget {
  Vec3 p_m;
  Mat3 R_m;
  Vec3 p_v;
};

/// Residuals of a configuration against a target. Angles in rad, lengths in m.
struct Errors {
  double pos_m = 0;    ///< ||p_m - p_m*||
  double rot_m = 0;    ///< angle between R_m and R_m*
  double pos_v = 0;    ///< ||p_v - p_v*||
  double rot_v = 0;    ///< angle between R_v and R_v* (EE IK)
  double lookat = 0;   ///< distance of p_t from the optical axis segment (Look-At IK)
  double upright = 0;  ///< |w_y . z| (Look-At IK)
  double view_angle = 0;  ///< angle between the optical axis and p_t - p_v (Look-At IK)
};

struct Result {
  Config q;             ///< always finite and within the joint limits
  Status status = Status::invalid_input;
  int iterations = 0;   ///< objective evaluations, of every restart
  int restarts = 0;     ///< restarts used (0: the warm start sufficed)
  double time_us = 0;
  double cost = 0;      ///< the objective at q
  Errors errors;
};

/// Objectives and their gradients, exposed so tests can check the analytic
/// gradients against finite differences. x holds c[0..15].
double ee_cost(const robot::RobotModel& model, const Settings& settings, const EeTarget& target,
               const SolveVector& x, SolveVector* gradient);
double lookat_cost(const robot::RobotModel& model, const Settings& settings, const LookAtTarget& target,
                   const SolveVector& x, SolveVector* gradient);

Errors ee_errors(const robot::RobotModel& model, const EeTarget& target, const Config& c);
Errors lookat_errors(const robot::RobotModel& model, const Settings& settings, const LookAtTarget& target,
                     const Config& c);

/// \brief The solver: holds NLopt's state, so use one per thread.
class Solver {
 public:
  /// The solver keeps a reference to `model`.
  explicit Solver(const robot::RobotModel& model, Settings settings = {});
  ~Solver();
  Solver(const Solver&) = delete;
  Solver& operator=(const Solver&) = delete;

  /// \brief Solves EE IK warm-started from q_start (clamped into the limits).
  Result solve(const EeTarget& target, const Config& q_start);
  /// \brief Solves Look-At IK warm-started from q_start (clamped into the limits).
  Result solve(const LookAtTarget& target, const Config& q_start);
  /// \brief Moves the gripper arm alone (rail and J1..J7) to the TCP pose
  /// (p_m, R_m); the viewpoint arm keeps q_start's joints exactly. For a
  /// camera that holds its pose (eval --viewpoint hold-after) or is parked
  /// (fixed-camera baselines). Converged on the TCP's tolerances.
  Result solve_gripper_arm(const Vec3& p_m, const Mat3& R_m, const Config& q_start);

  const Settings& settings() const { return settings_; }
  const robot::RobotModel& model() const { return model_; }

 private:
  struct Nlopt;
  template <typename Target>
  Result run(const Target& target, const Config& q_start, bool gripper_arm_only = false);
  template <typename Target>
  Result solve_once(const Target& target, const Config& start, bool gripper_arm_only);
  template <typename Target>
  Result solve_constrained(const Target& target, const Config& q_start, bool gripper_arm_only);
  template <typename Target>
  bool solve_arm(const Target& target, robot::Arm arm, const Settings& stage, std::chrono::steady_clock::time_point t0,
                 SolveVector& x, Result& result);

  const robot::RobotModel& model_;
  Settings settings_;
  std::unique_ptr<Nlopt> nlopt_;
};

}  // namespace lookat::ik
