#include "robot/mjcf.h"

#include <array>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace lookat::robot::mjcf {
namespace {

std::string num(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", std::abs(v) < 1e-15 ? 0.0 : v);
  return buffer;
}

std::string vec(double x, double y, double z) { return num(x) + " " + num(y) + " " + num(z); }

// Joint servos, J1..J7 then the rail: stiffness (N m/rad, N/m), damping and
// armature, tuned for a well-damped step response (about 0.3 s to settle)
// with the arms' gravity compensated by sim::World.
struct Servo {
  double kp, damping, armature, force;
};
constexpr std::array<Servo, 7> kArmServos = {{{3000, 150, 0.3, 300},
                                              {3000, 150, 0.3, 300},
                                              {2000, 80, 0.2, 200},
                                              {2000, 80, 0.2, 200},
                                              {1000, 30, 0.1, 100},
                                              {1000, 30, 0.1, 100},
                                              {500, 12, 0.05, 50}}};
constexpr Servo kRailServo = {20000, 1500, 5, 2000};

const char* arm_prefix(Arm arm) { return arm == Arm::manipulation ? "manip" : "view"; }

// Quaternion (w x y z) of a turn about x or z.
std::string quat_x(double angle) { return num(std::cos(angle / 2)) + " " + num(std::sin(angle / 2)) + " 0 0"; }
std::string quat_z(double angle) { return num(std::cos(angle / 2)) + " 0 0 " + num(std::sin(angle / 2)); }

// A wrist camera as labs mount one: on the hand, beside the fingers, tilted in
// so that the fingertips sit in the lower middle of the image. A camera only,
// no housing geom, so that the hand's mass and the physics stay as they were.
void write_wrist_camera(std::ostream& out, const RobotModel& model) {
  const Vec3 p_flange_wristcam(0.055, 0.0, 0.05);
  const Vec3 p_flange_aim(0.0, 0.0, model.p_flange_tcp.z() + 0.03);
  // MuJoCo cameras look along their -z: z = -(aim direction), x = flange y.
  const Vec3 z = -(p_flange_aim - p_flange_wristcam).normalized();
  const Vec3 x = Vec3::UnitY();
  const Vec3 y = z.cross(x);
  out << "<camera name=\"" << kWristCamera << "\" pos=\"" << vec(p_flange_wristcam.x(), p_flange_wristcam.y(),
                                                                     p_flange_wristcam.z())
      << "\" xyaxes=\"" << vec(x.x(), x.y(), x.z()) << " " << vec(y.x(), y.y(), y.z()) << "\" fovy=\"70\"/>\n";
}

void write_gripper(std::ostream& out, const RobotModel& model) {
  const double half = model.gripper_max_width / 2;
  const double tip = model.p_flange_tcp.z();
  out << "<geom class=\"hand\" type=\"cylinder\" size=\"0.04 0.02\" pos=\"0 0 0.02\"/>\n"
      << "<geom class=\"hand\" type=\"box\" size=\"0.025 0.065 0.03\" pos=\"0 0 0.07\"/>\n"
      << "<site name=\"" << kTcpSite << "\" pos=\"" << vec(0, 0, tip) << "\" quat=\"" << quat_x(M_PI)
      << "\" size=\"0.006\" rgba=\"1 0.5 0 1\"/>\n";
  write_wrist_camera(out, model);
  for (int side : {+1, -1}) {
    const std::string_view name = side > 0 ? kGripperLeftJoint : kGripperRightJoint;
    // Each finger slides along flange y; its inner face is at +-width/2.
    out << "<body name=\"" << (side > 0 ? "finger_left" : "finger_right") << "\" pos=\"0 0 0.1\">\n"
        << "<joint name=\"" << name << "\" type=\"slide\" axis=\"0 " << side << " 0\" range=\"0 " << num(half)
        << "\" damping=\"5\" armature=\"0.01\"/>\n"
        << "<geom class=\"finger\" type=\"box\" size=\"0.012 0.006 0.045\" pos=\""
        << vec(0, side * 0.006, tip - 0.1 - 0.035) << "\"/>\n"
        << "</body>\n";
  }
}

void write_camera(std::ostream& out, const RobotModel& model) {
  const Vec3& p = model.p_flange_cam;
  // MuJoCo cameras look along their -z with x right and y up: x = flange y,
  // y = flange x, so the optical axis is flange +z and the image right flange y.
  out << "<geom class=\"camera\" type=\"box\" size=\"0.02 0.045 0.015\" pos=\"" << vec(p.x(), p.y(), p.z() - 0.018)
      << "\"/>\n"
      << "<geom class=\"camera\" type=\"box\" size=\"0.03 0.01 0.025\" pos=\"" << vec(p.x() / 2, 0, p.z() / 2 - 0.01)
      << "\"/>\n"
      << "<camera name=\"" << kEgoCamera << "\" pos=\"" << vec(p.x(), p.y(), p.z())
      << "\" xyaxes=\"0 1 0 1 0 0\" fovy=\"" << num(model.camera_fovy_deg) << "\"/>\n"
      << "<site name=\"" << kCameraSite << "\" pos=\"" << vec(p.x(), p.y(), p.z()) << "\" size=\"0.005\"/>\n";
}

void write_arm(std::ostream& out, const RobotModel& model, Arm arm) {
  const ArmMount& mount = model.mounts[static_cast<int>(arm)];
  const std::string prefix = arm_prefix(arm);
  const int o = arm_offset(arm);
  const Vec3& b = mount.p_world_base0;
  // Rail and pedestal (static), then the carriage that slides along world y.
  const double rail_half = model.upper[o] + 0.12;
  out << "<geom class=\"rail\" type=\"box\" size=\"0.09 " << num(rail_half) << " 0.02\" pos=\""
      << vec(b.x(), b.y(), b.z() - 0.04) << "\"/>\n"
      << "<geom class=\"pedestal\" type=\"box\" size=\"0.12 " << num(rail_half) << " 0.37\" pos=\""
      << vec(b.x(), b.y(), b.z() - 0.43) << "\"/>\n"
      << "<body name=\"" << prefix << "_carriage\" pos=\"" << vec(b.x(), b.y(), b.z()) << "\">\n"
      << "<joint name=\"" << joint_name(o) << "\" type=\"slide\" axis=\"0 1 0\" range=\"" << num(model.lower[o]) << " "
      << num(model.upper[o]) << "\" damping=\"" << num(kRailServo.damping) << "\" armature=\""
      << num(kRailServo.armature) << "\"/>\n"
      << "<geom class=\"carriage\" type=\"box\" size=\"0.1 0.1 0.01\" pos=\"0 0 -0.01\"/>\n"
      << "<body name=\"" << link_body_name(arm, 0) << "\" quat=\"" << quat_z(mount.yaw) << "\">\n"
      << "<geom class=\"" << prefix << "\" type=\"cylinder\" size=\"0.06 0.06\" pos=\"0 0 0.06\"/>\n";
  // Body link_i sits in DH frame i-1 and turns about its z; the next body sits
  // at Tz(d) Tx(a) Rx(alpha) from it: the standard DH product.
  for (int i = 0; i < 7; ++i) {
    const DhRow& row = model.dh[i];
    const int j = o + 1 + i;
    const double radius = i < 4 ? 0.045 : 0.038;
    out << "<body name=\"" << link_body_name(arm, i + 1) << "\">\n"
        << "<joint name=\"" << joint_name(j) << "\" axis=\"0 0 1\" range=\"" << num(model.lower[j]) << " "
        << num(model.upper[j]) << "\" damping=\"" << num(kArmServos[i].damping) << "\" armature=\""
        << num(kArmServos[i].armature) << "\"/>\n"
        << "<geom class=\"" << prefix << "\" type=\"cylinder\" size=\"" << num(radius + 0.005) << " 0.045\"/>\n";
    if (std::hypot(row.a, row.d) > 1e-9) {
      out << "<geom class=\"" << prefix << "\" type=\"capsule\" size=\"" << num(radius) << "\" fromto=\"0 0 0 "
          << vec(row.a, 0, row.d) << "\"/>\n";
    }
    out << "<body name=\"" << frame_body_name(arm, i + 1) << "\" pos=\"" << vec(row.a, 0, row.d) << "\" quat=\"" << quat_x(row.alpha) << "\">\n";
  }
  if (arm == Arm::manipulation) {
    write_gripper(out, model);
  } else {
    write_camera(out, model);
  }
  for (int i = 0; i < 7; ++i) out << "</body>\n</body>\n";  // frame i+1 and link i+1
  out << "</body>\n</body>\n";                                // link0 and carriage
}

void write_actuators(std::ostream& out, const RobotModel& model) {
  out << "<actuator>\n";
  for (int j = 0; j < kConfigDim - 1; ++j) {
    const bool rail = j == kManipRail || j == kViewRail;
    const Servo& servo = rail ? kRailServo : kArmServos[(j % kArmDofs) - 1];
    out << "<position name=\"" << joint_name(j) << "\" joint=\"" << joint_name(j) << "\" kp=\"" << num(servo.kp)
        << "\" ctrlrange=\"" << num(model.lower[j]) << " " << num(model.upper[j]) << "\" forcerange=\""
        << num(-servo.force) << " " << num(servo.force) << "\"/>\n";
  }
  out << "<position name=\"gripper\" joint=\"" << kGripperLeftJoint << "\" kp=\"300\" ctrlrange=\"0 "
      << num(model.gripper_max_width / 2) << "\" forcerange=\"-40 40\"/>\n"
      << "</actuator>\n";
}

}  // namespace

std::string link_body_name(Arm arm, int link) { return std::string(arm_prefix(arm)) + "_link" + std::to_string(link); }

std::string frame_body_name(Arm arm, int frame) {
  return std::string(arm_prefix(arm)) + (frame == 7 ? "_flange" : "_frame" + std::to_string(frame));
}

std::string scene_xml(const RobotModel& model, const SceneExtras& extras) {
  std::ostringstream out;
  out << "<mujoco model=\"lookat_dual_xarm7\">\n"
      << "<compiler angle=\"radian\" autolimits=\"true\"/>\n"
      << "<option timestep=\"" << num(kTimestep) << "\"/>\n"
      << "<visual><global offwidth=\"1280\" offheight=\"960\"/><quality shadowsize=\"0\" offsamples=\"0\"/></visual>\n"
      << "<default>\n"
      << "<joint damping=\"2\" armature=\"0.1\"/>\n"
      << "<geom contype=\"0\" conaffinity=\"0\" density=\"800\"/>\n"
      << "<default class=\"manip\"><geom rgba=\"0.92 0.92 0.9 1\"/></default>\n"
      << "<default class=\"view\"><geom rgba=\"0.75 0.78 0.85 1\"/></default>\n"
      << "<default class=\"hand\"><geom rgba=\"0.2 0.2 0.22 1\"/></default>\n"
      << "<default class=\"finger\"><geom rgba=\"0.3 0.3 0.32 1\" contype=\"1\" conaffinity=\"1\" friction=\"1.5 0.02 "
         "0.001\" condim=\"4\"/></default>\n"
      << "<default class=\"camera\"><geom rgba=\"0.05 0.05 0.05 1\"/></default>\n"
      << "<default class=\"rail\"><geom rgba=\"0.35 0.35 0.38 1\"/></default>\n"
      << "<default class=\"pedestal\"><geom rgba=\"0.5 0.45 0.4 1\"/></default>\n"
      << "<default class=\"carriage\"><geom rgba=\"0.25 0.25 0.28 1\"/></default>\n"
      << "</default>\n"
      << "<asset>\n"
      << "<texture name=\"floor\" type=\"2d\" builtin=\"checker\" rgb1=\"0.3 0.32 0.35\" rgb2=\"0.25 0.27 0.3\" "
         "width=\"256\" height=\"256\"/>\n"
      << "<material name=\"floor\" texture=\"floor\" texrepeat=\"6 6\"/>\n"
      << "<material name=\"table\" rgba=\"0.62 0.5 0.38 1\"/>\n"
      << extras.assets << "</asset>\n"
      << "<worldbody>\n"
      << "<light pos=\"0 0 2.5\" dir=\"0 0 -1\" diffuse=\"0.8 0.8 0.8\" castshadow=\"false\"/>\n"
      << "<light pos=\"1 -1 2\" dir=\"-0.4 0.4 -0.8\" diffuse=\"0.3 0.3 0.3\" castshadow=\"false\"/>\n"
      << "<geom name=\"floor\" type=\"plane\" size=\"3 3 0.1\" pos=\"0 0 -0.8\" material=\"floor\" contype=\"1\" "
         "conaffinity=\"1\"/>\n"
      << "<geom name=\"table\" type=\"box\" size=\"0.3 0.55 0.4\" pos=\"0 0 -0.4\" material=\"table\" contype=\"1\" "
         "conaffinity=\"1\"/>\n"
      << "<camera name=\"" << kOverviewCamera << "\" pos=\"0 -1.35 0.95\" xyaxes=\"1 0 0 0 0.6 0.8\" fovy=\"50\"/>\n"
      << "<camera name=\"" << kTopCamera << "\" pos=\"0 0 1.3\" xyaxes=\"1 0 0 0 1 0\" fovy=\"50\"/>\n";
  write_arm(out, model, Arm::manipulation);
  write_arm(out, model, Arm::viewpoint);
  out << extras.worldbody << "</worldbody>\n"
      << "<equality><joint joint1=\"" << kGripperRightJoint << "\" joint2=\"" << kGripperLeftJoint
      << "\" polycoef=\"0 1 0 0 0\"/></equality>\n";
  write_actuators(out, model);
  out << "</mujoco>\n";
  return out.str();
}

}  // namespace lookat::robot::mjcf
