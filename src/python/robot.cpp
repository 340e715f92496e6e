// Python bindings of robot/: the 17-DOF model (joint names, limits, home, the
// TCP and camera mounts) and its forward kinematics with Jacobians.
#include <pybind11/stl.h>

#include "python/bindings.h"
#include "robot/kinematics.h"
#include "robot/mjcf.h"

namespace lookat::python {

void bind_robot(py::module_& m) {
  m.attr("CONFIG_DIM") = robot::kConfigDim;
  py::class_<Robot, std::shared_ptr<Robot>>(m, "Robot", R"(The 17-DOF dual-arm system: two xArm7 on linear rails.

Configuration c (17): [manip rail, manip J1..J7, view rail, view J1..J7, gripper width].
Robot() is the system of the docs' "Conventions"; its mounts can be edited
(p_flange_cam, p_flange_tcp) to model another camera or tool mount.)")
      .def(py::init([] { return std::make_shared<Robot>(Robot{robot::default_model()}); }),
           "The default robot (the study's).")
      .def_property_readonly_static("joint_names",
                                    [](py::object) {
                                      std::vector<std::string> names;
                                      for (int i = 0; i < robot::kConfigDim; ++i) names.emplace_back(robot::joint_name(i));
                                      return names;
                                    },
                                    "Names of the 17 entries of c.")
      .def_property_readonly("lower", [](const Robot& r) { return Eigen::VectorXd(r.model.lower); }, "Joint lower limits (17,).")
      .def_property_readonly("upper", [](const Robot& r) { return Eigen::VectorXd(r.model.upper); }, "Joint upper limits (17,).")
      .def_property_readonly("home", [](const Robot& r) { return Eigen::VectorXd(r.model.home); }, "The ready pose (17,).")
      .def_property_readonly("camera_fovy_deg", [](const Robot& r) { return r.model.camera_fovy_deg; },
                             "The ego camera's vertical field of view (degrees).")
      .def_property(
          "p_flange_cam", [](const Robot& r) { return geometry::Vec3(r.model.p_flange_cam); },
          [](Robot& r, const geometry::Vec3& p) { r.model.p_flange_cam = p; },
          "The camera's position in the viewpoint arm's flange frame (m). Set it before building solvers.")
      .def_property(
          "p_flange_tcp", [](const Robot& r) { return geometry::Vec3(r.model.p_flange_tcp); },
          [](Robot& r, const geometry::Vec3& p) { r.model.p_flange_tcp = p; },
          "The TCP's position in the gripper arm's flange frame (m). Set it before building solvers.")
      .def("copy", [](const Robot& r) { return std::make_shared<Robot>(r); }, "An independent copy to edit.")
      .def("mjcf", [](const Robot& r) { return robot::mjcf::scene_xml(r.model); },
           "The robot's scene as MJCF text (what lookat mjcf writes): mujoco.MjModel.from_xml_string(robot.mjcf()). "
           "Sites 'tcp' and 'camera' are the TCP and camera frames of fk(); joints are named as joint_names.")
      .def("fk", [](const Robot& r, const py::array_t<double, py::array::c_style | py::array::forcecast>& q) {
            const robot::Kinematics k = robot::forward_kinematics(r.model, config_from(q, "q"));
            py::dict out;
            out["T_world_tcp"] = transform(k.tcp.p_world, k.tcp.R_world);
            out["T_world_cam"] = transform(k.camera.p_world, k.camera.R_world);
            out["J_tcp"] = Eigen::MatrixXd(k.tcp.jacobian);
            out["J_cam"] = Eigen::MatrixXd(k.camera.jacobian);
            return out;
          },
          py::arg("q"), R"(Forward kinematics of configuration q (17,), float64.

Returns a dict: T_world_tcp and T_world_cam (4x4 homogeneous transforms in the
world frame), and J_tcp, J_cam (6x8 geometric Jacobians over each arm's rail
and 7 joints: rows 0-2 linear, 3-5 angular velocity, world frame).)")
      .def("clamp", [](const Robot& r, const py::array_t<double, py::array::c_style | py::array::forcecast>& q) {
            return Eigen::VectorXd(robot::clamp_to_limits(r.model, config_from(q, "q")));
          }, py::arg("q"), "q clamped into the joint limits.")
      .def("within_limits", [](const Robot& r, const py::array_t<double, py::array::c_style | py::array::forcecast>& q,
                               double tolerance) { return robot::within_limits(r.model, config_from(q, "q"), tolerance); },
           py::arg("q"), py::arg("tolerance") = 1e-9, "Whether every entry of q is finite and within the limits.")
      .def("__repr__", [](const Robot& r) {
        std::ostringstream s;
        s << "lookat.Robot(dofs=17, p_flange_cam=[" << r.model.p_flange_cam.x() << ", " << r.model.p_flange_cam.y()
          << ", " << r.model.p_flange_cam.z() << "], camera_fovy_deg=" << r.model.camera_fovy_deg << ")";
        return s.str();
      });
}

}  // namespace lookat::python
