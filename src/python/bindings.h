// The binding functions of the Python module, one per library module, and
// what they share: numpy checks of shapes, and the Robot the Python side holds.
#pragma once

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <memory>
#include <string>

#include "robot/robot_model.h"

namespace lookat::python {

namespace py = pybind11;

/// What Python's `lookat.Robot` holds: a model of its own, which solvers keep
/// a reference to (they keep the Robot alive on the Python side).
struct Robot {
  robot::RobotModel model;
};

void bind_robot(py::module_& m);
void bind_ik(py::module_ m);
void bind_spaces(py::module_ m);
void bind_env(py::module_& m);

/// \brief A configuration c from a float64 array of 17 numbers; throws
/// ValueError naming `what` and the shape it got.
robot::Config config_from(const py::array_t<double, py::array::c_style | py::array::forcecast>& a, const char* what);
/// \brief A length-n vector from a float64 array; ValueError otherwise.
Eigen::VectorXd vector_from(const py::array_t<double, py::array::c_style | py::array::forcecast>& a, long n,
                            const char* what);
/// \brief A 4x4 homogeneous transform from a position and a rotation.
Eigen::Matrix4d transform(const geometry::Vec3& p, const geometry::Mat3& R);

}  // namespace lookat::python
