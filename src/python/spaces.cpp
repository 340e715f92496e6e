// Python bindings of spaces/: the seven state-action spaces (and M_C, M_E),
// their layouts, and encode / decode between a configuration and a space's
// vector (decode through the space's IK, warm-started from the current joints).
#include <pybind11/stl.h>

#include <sstream>

#include "python/bindings.h"
#include "spaces/spaces.h"

namespace lookat::python {
namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

const spaces::Space& space_of(const py::object& space) {
  if (py::isinstance<py::str>(space)) return spaces::by_name(space.cast<std::string>());  // ValueError naming the spaces
  return space.cast<const spaces::Space&>();
}

std::string rotation_name(spaces::Rotation r) {
  switch (r) {
    case spaces::Rotation::euler: return "euler";
    case spaces::Rotation::quaternion: return "quaternion";
    case spaces::Rotation::axis_angle: return "axis_angle";
    case spaces::Rotation::none: break;
  }
  return "none";
}

}  // namespace

void bind_spaces(py::module_ m) {
  py::class_<spaces::Space>(m, "Space", "A state-action space: its name, size, layout and inverse.")
      .def_property_readonly("name", [](const spaces::Space& s) { return std::string(s.name); })
      .def_readonly("dim", &spaces::Space::dim, "Numbers in the space's vector.")
      .def_property_readonly("rotation", [](const spaces::Space& s) { return rotation_name(s.rotation); },
                             "The representation of its rotations: none, euler, quaternion or axis_angle.")
      .def_readonly("camera_rotation", &spaces::Space::camera_rotation,
                    "Whether it carries the camera's orientation (E spaces) or lets Look-At IK aim it (L spaces).")
      .def_property_readonly("inverse", [](const spaces::Space& s) { return std::string(spaces::inverse_name(s.inverse)); },
                             "How a vector goes back to joints: identity, EE IK or Look-At IK.")
      .def_readonly("viewpoint_arm", &spaces::Space::viewpoint_arm, "Whether the space moves the viewpoint arm.")
      .def_property_readonly("description", [](const spaces::Space& s) { return std::string(s.description); })
      .def_property_readonly("layout", [](const spaces::Space& s) { return spaces::layout(s); },
                             "The layout as text, e.g. 'p_m(3) eul_m(3) p_v(3) g(1)'.")
      .def_property_readonly("labels", [](const spaces::Space& s) { return spaces::labels(s); },
                             "One label per dimension, e.g. 'p_m.x', 'q_m.w', 'g'.")
      .def("__repr__", [](const spaces::Space& s) {
        return "lookat.spaces.Space('" + std::string(s.name) + "', dim=" + std::to_string(s.dim) + ", inverse=" +
               std::string(spaces::inverse_name(s.inverse)) + ")";
      })
      .def("__eq__", [](const spaces::Space& a, const spaces::Space& b) { return a.name == b.name; });

  m.def("all", [] {
        std::vector<spaces::Space> out(spaces::all().begin(), spaces::all().end());
        return out;
      }, "The paper's seven spaces in its order: C, E_E, E_Q, E_AA, L_E, L_Q, L_AA.");
  m.def("manipulation_only", [] {
        std::vector<spaces::Space> out(spaces::manipulation_only().begin(), spaces::manipulation_only().end());
        return out;
      }, "M_C and M_E: the gripper arm only, for fixed-camera baselines.");
  m.def("by_name", [](const std::string& name) { return spaces::by_name(name); }, py::arg("name"),
        "A space by name; ValueError naming the valid ones.");
  m.def("names", [] {
        std::vector<std::string> names;
        for (const spaces::Space& s : spaces::all()) names.emplace_back(s.name);
        for (const spaces::Space& s : spaces::manipulation_only()) names.emplace_back(s.name);
        return names;
      }, "Every space's name: the seven, then M_C and M_E.");
  m.def("encode", [](const py::object& space, const Array& q, const std::shared_ptr<Robot>& robot,
                     const std::string& rotation_frame) {
        const spaces::Space& s = space_of(space);
        return spaces::encode(s, model_of(robot), config_from(q, "q"), spaces::parse_rotation_frame(rotation_frame));
      }, py::arg("space"), py::arg("q"), py::arg("robot") = nullptr,
      py::arg("rotation_frame") = std::string(spaces::rotation_frame_name(spaces::kDefaultRotationFrame)),
      "The space's vector (dim,) for configuration q (17,): positions in the world frame, rotations in each arm's "
      "mount frame (rotation_frame='arm_mount') or in the world frame ('world'); space: a Space or its name; "
      "robot: the default's when None.");
  m.def("decode", [](const py::object& space, const Array& x, const Array& q_now, const std::shared_ptr<Robot>& robot,
                     const std::string& rotation_frame) {
        const spaces::RotationFrame frame = spaces::parse_rotation_frame(rotation_frame);
        const spaces::Space& s = space_of(space);
        const Eigen::VectorXd v = vector_from(x, s.dim, "x");
        const robot::Config q0 = config_from(q_now, "q_now");
        const robot::RobotModel& model = model_of(robot);
        spaces::Decoded d;
        {
          py::gil_scoped_release release;
          ik::Solver solver(model);
          d = spaces::decode(s, solver, v, q0, frame);
        }
        return py::make_tuple(Eigen::VectorXd(d.q), std::string(ik::status_name(d.ik.status)));
      }, py::arg("space"), py::arg("x"), py::arg("q_now"), py::arg("robot") = nullptr,
      py::arg("rotation_frame") = std::string(spaces::rotation_frame_name(spaces::kDefaultRotationFrame)),
      R"(The configuration for the space's vector x, warm-started from q_now (17,), through the space's inverse
(identity, EE IK or Look-At IK; quaternions and axes are normalised first). Returns (q (17,), status).)");
}

}  // namespace lookat::python
