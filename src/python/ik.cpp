// Python bindings of ik/: EESolver and LookAtSolver, one target at a time or
// a batch of targets on several threads (one NLopt solver each), with the GIL
// released while they solve.
#include <pybind11/stl.h>

#include <algorithm>
#include <atomic>
#include <sstream>
#include <thread>
#include <vector>

#include "ik/ik_solver.h"
#include "python/bindings.h"

namespace lookat::python {
namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

// A solver bound to a Robot the Python side keeps alive.
template <bool LookAt>
struct SolverHandle {
  std::shared_ptr<Robot> robot;
  ik::Settings settings;
  std::unique_ptr<ik::Solver> solver;
  SolverHandle(std::shared_ptr<Robot> r, ik::Settings s)
      : robot(std::move(r)), settings(s), solver(std::make_unique<ik::Solver>(robot->model, settings)) {}
};
using EeHandle = SolverHandle<false>;
using LookAtHandle = SolverHandle<true>;

ik::Settings make_settings(int restarts, int max_evaluations, double lookat_weight, double upright_weight,
                           const geometry::Vec3& lookat_offset, const std::string& formulation) {
  ik::Settings s;
  s.formulation = ik::formulation_from_name(formulation);  // std::invalid_argument: ValueError
  if (restarts < 0) throw py::value_error("restarts must be at least 0, got " + std::to_string(restarts));
  if (max_evaluations < 1) throw py::value_error("max_evaluations must be at least 1");
  s.restarts = restarts;
  s.max_evaluations = max_evaluations;
  s.weights.lookat = lookat_weight;
  s.weights.upright = upright_weight;
  s.lookat_offset = lookat_offset;
  return s;
}

// A rotation: orthonormal (R^T R = I) and right-handed (det R = +1), within 1e-6.
void require_rotation(const geometry::Mat3& R, const char* what) {
  const double off = (R.transpose() * R - geometry::Mat3::Identity()).cwiseAbs().maxCoeff();
  if (off > 1e-6 || R.determinant() < 0) {
    throw py::value_error(std::string(what) + " is no rotation matrix: |R^T R - I| reaches " + std::to_string(off) +
                          ", det R = " + std::to_string(R.determinant()) + " (it must be orthonormal with det +1)");
  }
}

geometry::Mat3 rotation_from(const Array& a, const char* what) {
  if (a.ndim() != 2 || a.shape(0) != 3 || a.shape(1) != 3) {
    throw py::value_error(std::string(what) + " must be a 3x3 rotation matrix (float64)");
  }
  require_finite(Eigen::Map<const Eigen::VectorXd>(a.data(), 9), what);
  const geometry::Mat3 R = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(a.data());
  require_rotation(R, what);
  return R;
}

// Rows of an (N, ...) array, or one row repeated when it has no N.
struct Rows {
  const double* data;
  long n, size;  // n rows of size numbers; n == 1 and broadcast: one row for all
  bool broadcast;
  const double* row(long i) const { return data + (broadcast ? 0 : i) * size; }
};
Rows rows_of(const Array& a, long size, int single_ndim, const char* what) {
  require_finite(Eigen::Map<const Eigen::VectorXd>(a.data(), a.size()), what);
  if (a.ndim() == single_ndim && a.size() == size) return {a.data(), 1, size, true};
  if (a.ndim() == single_ndim + 1 && a.size() == a.shape(0) * size) return {a.data(), static_cast<long>(a.shape(0)), size, false};
  throw py::value_error(std::string(what) + " must hold " + std::to_string(size) + " numbers per target, as shape (N, ...) "
                        "or one for every target");
}

py::dict result_dict(const ik::Result& r) {
  py::dict d;
  d["q"] = Eigen::VectorXd(r.q);
  d["status"] = std::string(ik::status_name(r.status));
  d["iterations"] = r.iterations;
  d["restarts"] = r.restarts;
  d["time_us"] = r.time_us;
  d["pos_err_m"] = r.errors.pos_m;
  d["rot_err_rad"] = r.errors.rot_m;
  d["cam_pos_err_m"] = r.errors.pos_v;
  d["cam_rot_err_rad"] = r.errors.rot_v;
  d["lookat_err_m"] = r.errors.lookat;
  d["upright_err"] = r.errors.upright;
  return d;
}

// Solves n targets on `threads` threads, each with a solver of its own; the
// i-th answer depends only on the i-th target and start, so the result does
// not depend on the thread count.
template <typename MakeTarget>
std::pair<Eigen::MatrixXd, std::vector<std::string>> solve_many(const Robot& robot, const ik::Settings& settings,
                                                                 long n, int threads, const Rows& q_start,
                                                                 const MakeTarget& target_of) {
  Eigen::Matrix<double, Eigen::Dynamic, robot::kConfigDim, Eigen::RowMajor> q(n, robot::kConfigDim);
  std::vector<ik::Status> status(static_cast<size_t>(n));
  Interrupt interrupt;
  {
    py::gil_scoped_release release;
    const int workers = std::max(1, std::min<int>(threads > 0 ? threads : static_cast<int>(std::thread::hardware_concurrency()),
                                                  static_cast<int>(n)));
    std::atomic<long> next{0};
    const auto work = [&] {
      ik::Solver solver(robot.model, settings);
      for (long i; !interrupt.requested() && (i = next++) < n;) {
        const ik::Result r = solver.solve(target_of(i), Eigen::Map<const robot::Config>(q_start.row(i)));
        q.row(i) = r.q.transpose();
        status[static_cast<size_t>(i)] = r.status;
      }
    };
    // The calling thread solves too, and so looks for Ctrl-C between its solves.
    std::vector<std::jthread> pool;
    for (int w = 1; w < workers; ++w) pool.emplace_back(work);
    work();
  }
  interrupt.raise_if_requested();
  std::vector<std::string> names;
  for (ik::Status s : status) names.emplace_back(ik::status_name(s));
  return {q, names};
}

// Every row of an (N, 3, 3) batch of rotations (or its one broadcast row) is a rotation.
void require_rotations(const Rows& rows, const char* what) {
  for (long i = 0; i < (rows.broadcast ? 1 : rows.n); ++i) {
    require_finite(Eigen::Map<const Eigen::VectorXd>(rows.row(i), 9), what);
    const geometry::Mat3 R = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(rows.row(i));
    require_rotation(R, (std::string(what) + "[" + std::to_string(i) + "]").c_str());
  }
}

long batch_size(std::initializer_list<const Rows*> rows) {
  long n = 1;
  for (const Rows* r : rows) {
    if (r->broadcast) continue;
    if (n != 1 && r->n != n) throw py::value_error("the batch's arrays disagree in their number of targets");
    n = r->n;
  }
  return n;
}

constexpr const char* kSettingsDoc = R"(
restarts: solves from other starts when the warm start misses (32, as `lookat ik`; 0 inside the spaces' decode).
max_evaluations: objective evaluations per solve. lookat_weight, upright_weight: the look-at and upright
costs' weights. lookat_offset: the visual target's offset from the TCP (world frame, m).
formulation: "weighted" (the paper's sum of terms, what the study uses) or "tcp_constrained" (the TCP pose
held as a constraint, the camera's terms the objective; a miss is "tcp_unreachable", "camera_unreachable" or
"camera_at_target").)";

}  // namespace

void bind_ik(py::module_ m) {
  py::class_<EeHandle>(m, "EESolver", (std::string(R"(End-Effector IK: both arms to a TCP pose and a camera pose.

EESolver(robot, restarts=32, ...).)") + kSettingsDoc).c_str())
      .def(py::init([](std::shared_ptr<Robot> robot, int restarts, int max_evaluations, const std::string& formulation) {
             return EeHandle(std::move(robot),
                             make_settings(restarts, max_evaluations, 0.5, 0.5, geometry::Vec3::Zero(), formulation));
           }),
           py::arg("robot"), py::arg("restarts") = ik::kInteractiveRestarts, py::arg("max_evaluations") = 400,
           py::arg("formulation") = "weighted")
      .def("solve", [](EeHandle& h, const Array& p_m, const Array& R_m, const Array& p_v, const Array& R_v,
                       const Array& q_start) {
             const ik::EeTarget t{vector_from(p_m, 3, "p_m"), rotation_from(R_m, "R_m"), vector_from(p_v, 3, "p_v"),
                                  rotation_from(R_v, "R_v")};
             const robot::Config q0 = config_from(q_start, "q_start");
             ik::Result r;
             {
               py::gil_scoped_release release;
               r = h.solver->solve(t, q0);
             }
             return result_dict(r);
           },
           py::arg("p_m"), py::arg("R_m"), py::arg("p_v"), py::arg("R_v"), py::arg("q_start"),
           R"(Solves for the TCP at (p_m, R_m) and the camera frame at (p_v, R_v) (z its optical axis), warm-started from
q_start (17,). Returns a dict: q (17,), status ("converged", "not_converged", "invalid_input", or the
tcp_constrained formulation's misses),
iterations, restarts, time_us and the residuals (pos_err_m, rot_err_rad, cam_pos_err_m, cam_rot_err_rad).)")
      .def("solve_batch", [](EeHandle& h, const Array& p_m, const Array& R_m, const Array& p_v, const Array& R_v,
                             const Array& q_start, int threads) {
             const Rows pm = rows_of(p_m, 3, 1, "p_m"), rm = rows_of(R_m, 9, 2, "R_m"), pv = rows_of(p_v, 3, 1, "p_v"),
                        rv = rows_of(R_v, 9, 2, "R_v"), q0 = rows_of(q_start, robot::kConfigDim, 1, "q_start");
             const long n = batch_size({&pm, &rm, &pv, &rv, &q0});
             require_rotations(rm, "R_m");
             require_rotations(rv, "R_v");
             using RowMat = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>;
             return solve_many(*h.robot, h.settings, n, threads, q0, [&](long i) {
               return ik::EeTarget{Eigen::Map<const geometry::Vec3>(pm.row(i)), RowMat(rm.row(i)),
                                   Eigen::Map<const geometry::Vec3>(pv.row(i)), RowMat(rv.row(i))};
             });
           },
           py::arg("p_m"), py::arg("R_m"), py::arg("p_v"), py::arg("R_v"), py::arg("q_start"), py::arg("threads") = 0,
           R"(Solves N targets (arrays of shape (N, 3), (N, 3, 3), ...; one row for all where a target part or q_start
has no N) on `threads` threads (0: every core). Returns (q of shape (N, 17), a list of N statuses); the
answers do not depend on the thread count.)")
      .def("__repr__", [](const EeHandle& h) {
        return "lookat.ik.EESolver(restarts=" + std::to_string(h.settings.restarts) + ", formulation='" +
               std::string(ik::formulation_name(h.settings.formulation)) + "')";
      });

  py::class_<LookAtHandle>(m, "LookAtSolver", (std::string(R"(Look-At IK: the TCP to a pose, the camera to a position,
aimed at the visual target (TCP + lookat_offset) and kept upright.

LookAtSolver(robot, restarts=32, ...).)") + kSettingsDoc).c_str())
      .def(py::init([](std::shared_ptr<Robot> robot, int restarts, int max_evaluations, double lookat_weight,
                       double upright_weight, const geometry::Vec3& lookat_offset, const std::string& formulation) {
             return LookAtHandle(std::move(robot), make_settings(restarts, max_evaluations, lookat_weight,
                                                                 upright_weight, lookat_offset, formulation));
           }),
           py::arg("robot"), py::arg("restarts") = ik::kInteractiveRestarts, py::arg("max_evaluations") = 400,
           py::arg("lookat_weight") = 0.5, py::arg("upright_weight") = 0.5,
           py::arg("lookat_offset") = geometry::Vec3::Zero(), py::arg("formulation") = "weighted")
      .def("solve", [](LookAtHandle& h, const Array& p_m, const Array& R_m, const Array& p_v, const Array& q_start) {
             const ik::LookAtTarget t{vector_from(p_m, 3, "p_m"), rotation_from(R_m, "R_m"), vector_from(p_v, 3, "p_v")};
             const robot::Config q0 = config_from(q_start, "q_start");
             ik::Result r;
             {
               py::gil_scoped_release release;
               r = h.solver->solve(t, q0);
             }
             return result_dict(r);
           },
           py::arg("p_m"), py::arg("R_m"), py::arg("p_v"), py::arg("q_start"),
           R"(Solves for the TCP at (p_m, R_m) and the camera at p_v looking at the visual target, warm-started
from q_start (17,). Returns a dict: q, status, iterations, restarts, time_us and the residuals
(pos_err_m, rot_err_rad, cam_pos_err_m, lookat_err_m, upright_err).)")
      .def("solve_batch", [](LookAtHandle& h, const Array& p_m, const Array& R_m, const Array& p_v,
                             const Array& q_start, int threads) {
             const Rows pm = rows_of(p_m, 3, 1, "p_m"), rm = rows_of(R_m, 9, 2, "R_m"), pv = rows_of(p_v, 3, 1, "p_v"),
                        q0 = rows_of(q_start, robot::kConfigDim, 1, "q_start");
             const long n = batch_size({&pm, &rm, &pv, &q0});
             require_rotations(rm, "R_m");
             using RowMat = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>;
             return solve_many(*h.robot, h.settings, n, threads, q0, [&](long i) {
               return ik::LookAtTarget{Eigen::Map<const geometry::Vec3>(pm.row(i)), RowMat(rm.row(i)),
                                       Eigen::Map<const geometry::Vec3>(pv.row(i))};
             });
           },
           py::arg("p_m"), py::arg("R_m"), py::arg("p_v"), py::arg("q_start"), py::arg("threads") = 0,
           R"(Solves N targets on `threads` threads (0: every core), as EESolver.solve_batch does.)")
      .def("__repr__", [](const LookAtHandle& h) {
        return "lookat.ik.LookAtSolver(restarts=" + std::to_string(h.settings.restarts) + ", formulation='" +
               std::string(ik::formulation_name(h.settings.formulation)) + "')";
      });
}

}  // namespace lookat::python
