// The binding functions of the Python extensions, one per library module, and
// what they share: numpy checks of shapes, the Robot the Python side holds,
// the dict of an observation and of an evaluation. The core extension
// (lookat._lookat) links no libtorch; the policy extension
// (lookat._lookat_policy) holds the trained policy and its evaluation.
#pragma once

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "env/env.h"
#include "eval/rollouts.h"
#include "observation/observation.h"
#include "robot/robot_model.h"

namespace lookat::python {

namespace py = pybind11;

/// What Python's `lookat.Robot` holds: a model of its own, which solvers keep
/// a reference to (they keep the Robot alive on the Python side).
struct Robot {
  robot::RobotModel model;
};

/// What Python's `lookat.EnvCore` holds: the environment and the Robot its
/// model belongs to.
struct EnvHandle {
  std::shared_ptr<Robot> robot;
  std::unique_ptr<env::Env> env;
};

/// \brief An array of `n` rows of `shape` (no leading axis when not batched), row i
/// filled from `source(i)`.
template <typename T, typename Source>
py::array_t<T> rows(long n, std::vector<py::ssize_t> shape, bool batched, const Source& source) {
  if (batched) shape.insert(shape.begin(), n);
  py::array_t<T> a(shape);
  long row_size = 1;
  for (size_t k = batched ? 1 : 0; k < shape.size(); ++k) row_size *= shape[k];
  T* out = a.mutable_data();
  for (long i = 0; i < n; ++i) source(i, out + i * row_size);
  return a;
}

/// How an observation lies in Python's dict (python/observation.cpp).
struct ObsLayout {
  long agent_dim = 0;  ///< the space's dim: "agent_pos"
  long extra_dim = 0;  ///< "environment_state" (privileged) or "visible" (visible mode)
  observation::ObsMode mode = observation::ObsMode::image;
  std::string camera;  ///< the key of "pixels"
  int image_width = 0, image_height = 0;
};
ObsLayout layout_of(const spaces::Space& space, observation::ObsMode mode, sim::View camera, int image_width,
                    int image_height, long extra_dim);
/// \brief Observations as one dict (batched: arrays with a leading axis).
py::dict observation_dict(const std::vector<const observation::Observation*>& obs, const ObsLayout& layout,
                          bool batched);
/// \brief The observations a dict holds (one, or one per row when batched);
/// KeyError or ValueError naming a missing or misshapen field.
std::vector<observation::Observation> observations_from(const py::dict& obs, const ObsLayout& layout, bool batched);

void bind_robot(py::module_& m);
void bind_ik(py::module_ m);
void bind_spaces(py::module_ m);
void bind_env(py::module_& m);
void bind_expert(py::module_& m);
void bind_data(py::module_& m);
void bind_eval(py::module_& m);
// The policy extension's (lookat._lookat_policy: libtorch).
void bind_policy(py::module_& m);
void bind_eval_policy(py::module_& m);

/// \brief A configuration c from a float64 array of 17 numbers; throws
/// ValueError naming `what` and the shape it got.
robot::Config config_from(const py::array_t<double, py::array::c_style | py::array::forcecast>& a, const char* what);
/// \brief A length-n vector from a float64 array; ValueError otherwise.
Eigen::VectorXd vector_from(const py::array_t<double, py::array::c_style | py::array::forcecast>& a, long n,
                            const char* what);
/// \brief The model a Python Robot holds, or the default robot's when None.
const robot::RobotModel& model_of(const std::shared_ptr<Robot>& robot);
/// \brief FileNotFoundError "<path>: <what to do>" when nothing is there.
void require_exists(const std::string& path, const std::string& remedy);
/// \brief ValueError naming `what` and the index when a number is NaN or infinite.
void require_finite(const Eigen::Ref<const Eigen::VectorXd>& v, const char* what);
/// Ctrl-C while C++ works with the GIL released: requested() may be asked from
/// any thread, and on the thread that called in (Python's main thread, where
/// signals arrive) it runs Python's signal handlers, at most every 50 ms;
/// raise_if_requested(), with the GIL held again, raises the KeyboardInterrupt.
class Interrupt {
 public:
  bool requested();
  void raise_if_requested() const;

 private:
  const std::thread::id caller_ = std::this_thread::get_id();
  std::atomic<bool> requested_ = false;
  std::mutex poll_;
  std::chrono::steady_clock::time_point last_poll_{};
};

/// \brief Rollouts of an actor on the seeds, as lookat.evaluate answers them
/// (the summary's keys and one record per seed, in seed order).
py::dict evaluate_actor(const eval::Actor& actor, const robot::RobotModel& model, const std::vector<std::uint64_t>& seeds,
                        int workers, const std::string& viewpoint, const std::string& image, const std::string& donor);
/// \brief A 4x4 homogeneous transform from a position and a rotation.
Eigen::Matrix4d transform(const geometry::Vec3& p, const geometry::Mat3& R);

}  // namespace lookat::python
