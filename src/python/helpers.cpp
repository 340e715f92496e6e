// What the binding files share (python/bindings.h): numpy checks of shapes
// and values, the Robot's model, the errors Python users catch. Linked into
// both extensions, the core and the policy.
#include <cmath>
#include <filesystem>
#include <sstream>

#include "python/bindings.h"

namespace lookat::python {

robot::Config config_from(const py::array_t<double, py::array::c_style | py::array::forcecast>& a, const char* what) {
  if (a.ndim() != 1 || a.shape(0) != robot::kConfigDim) {
    std::ostringstream shape;
    for (py::ssize_t i = 0; i < a.ndim(); ++i) shape << (i ? ", " : "") << a.shape(i);
    throw py::value_error(std::string(what) + " must be a float64 array of shape (17,), got shape (" + shape.str() + ")");
  }
  const robot::Config c = Eigen::Map<const robot::Config>(a.data());
  require_finite(c, what);
  return c;
}

const robot::RobotModel& model_of(const std::shared_ptr<Robot>& robot) {
  return robot ? robot->model : robot::default_model();
}

void require_exists(const std::string& path, const std::string& remedy) {
  if (std::filesystem::exists(path)) return;
  PyErr_SetString(PyExc_FileNotFoundError, (path + ": " + remedy).c_str());
  throw py::error_already_set();
}

void require_finite(const Eigen::Ref<const Eigen::VectorXd>& v, const char* what) {
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) {
      throw py::value_error(std::string(what) + " must be finite, got " + std::to_string(v[i]) + " at index " +
                            std::to_string(i));
    }
  }
}

Eigen::VectorXd vector_from(const py::array_t<double, py::array::c_style | py::array::forcecast>& a, long n,
                            const char* what) {
  if (a.ndim() != 1 || a.shape(0) != n) {
    throw py::value_error(std::string(what) + " must be a float64 array of shape (" + std::to_string(n) + ",), got " +
                          std::to_string(a.ndim()) + " dimension(s) of size " + std::to_string(a.size()));
  }
  Eigen::VectorXd v = Eigen::Map<const Eigen::VectorXd>(a.data(), n);
  require_finite(v, what);
  return v;
}

Eigen::Matrix4d transform(const geometry::Vec3& p, const geometry::Mat3& R) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = R;
  T.topRightCorner<3, 1>() = p;
  return T;
}

bool Interrupt::requested() {
  if (requested_) return true;
  if (std::this_thread::get_id() != caller_) return false;
  const std::lock_guard lock(poll_);
  const auto now = std::chrono::steady_clock::now();
  if (now - last_poll_ < std::chrono::milliseconds(50)) return false;
  last_poll_ = now;
  const py::gil_scoped_acquire gil;
  if (PyErr_CheckSignals() != 0) requested_ = true;  // the KeyboardInterrupt stays set on this thread
  return requested_;
}

void Interrupt::raise_if_requested() const {
  if (requested_) throw py::error_already_set();
}

}  // namespace lookat::python
