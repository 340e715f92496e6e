// The teleoperation command layer and a scripted session, without a window.
#include <gtest/gtest.h>

#include <sstream>

#include "data/dataset.h"
#include "robot/kinematics.h"
#include "support/temp_dir.h"
#include "teleop/session.h"

namespace lookat::teleop {
namespace {

std::vector<ScriptEvent> script(const std::string& text) {
  std::istringstream in(text);
  return parse_input_script(in, "test.jsonl");
}

std::string error_of(const std::string& text) {
  try {
    script(text);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(Teleop, ScriptsAreReadAndBadLinesNamed) {
  const auto events = script("{\"t\": 0, \"axis\": \"x\", \"value\": 0.5}\n\n{\"t\": 1.5, \"action\": \"save\"}\n"
                             "{\"t\": 0.2, \"axis\": \"gripper\", \"value\": -1}\n");
  ASSERT_EQ(events.size(), 3u);
  EXPECT_EQ(*events[0].axis, Axis::x);
  EXPECT_DOUBLE_EQ(events[0].value, 0.5);
  EXPECT_EQ(*events[1].action, Action::save);
  EXPECT_DOUBLE_EQ(events[2].t, 0.2);  // a new episode's clock starts again
  EXPECT_NE(error_of("{\"t\": 0, \"axis\": \"w\", \"value\": 1}\n").find("test.jsonl:1: unknown axis 'w'; axes are x, y"),
            std::string::npos);
  EXPECT_NE(error_of("\n{\"t\": 0, \"axis\": \"x\", \"value\": 2}\n").find("test.jsonl:2: value must be in [-1, 1]"),
            std::string::npos);
  EXPECT_NE(error_of("{\"t\": 1, \"axis\": \"x\", \"value\": 0}\n{\"t\": 0.5, \"axis\": \"y\", \"value\": 0}\n")
                .find("t goes back"),
            std::string::npos);
  EXPECT_NE(error_of("{\"t\": 0, \"action\": \"jump\"}\n").find("unknown action 'jump'"), std::string::npos);
  EXPECT_NE(error_of("t=0\n").find("not a JSON object"), std::string::npos);
  EXPECT_NE(error_of("{\"axis\": \"x\", \"value\": 0}\n").find("needs \"t\""), std::string::npos);
}

TEST(Teleop, TheGripperMovesAsCommandedAndTheCameraLooksAtIt) {
  sim::World world("pick_place");
  ik::Solver solver(world.model());
  Session session(world, solver, 3);
  const robot::Vec3 p0 = robot::forward_kinematics(world.model(), world.command()).tcp.p_world;
  Command c;
  c[Axis::y] = 1.0;
  for (int i = 0; i < 50; ++i) session.step(c);  // 1 s at full speed along y
  c[Axis::y] = 0.0;
  for (int i = 0; i < 50; ++i) session.step(c);  // let the camera arrive and the servos settle
  EXPECT_NEAR(session.time_s(), 2.0, 1e-9);
  const robot::Kinematics k = robot::forward_kinematics(world.model(), world.configuration());
  EXPECT_NEAR(k.tcp.p_world.y() - p0.y(), kMaxLinearSpeed, 0.01);
  EXPECT_NEAR(k.tcp.p_world.x(), p0.x(), 0.01);
  EXPECT_NEAR(k.tcp.p_world.z(), p0.z(), 0.01);
  // The camera has left its parked pose and looks at the gripper from the offset.
  EXPECT_LT((k.camera.p_world - (k.tcp.p_world + kCameraOffset)).norm(), 0.03);
  const robot::Vec3 to_tcp = (k.tcp.p_world - k.camera.p_world).normalized();
  EXPECT_GT(to_tcp.dot(k.camera.R_world.col(2)), 0.99);
}

TEST(Teleop, AScriptGivesTheSameDatasetEveryTimeMarkedAsTeleoperated) {
  testing::TempDir dir;
  const auto events = script(
      "{\"t\": 0, \"axis\": \"z\", \"value\": -0.5}\n"
      "{\"t\": 0.4, \"axis\": \"z\", \"value\": 0}\n"
      "{\"t\": 0.4, \"axis\": \"gripper\", \"value\": -1}\n"
      "{\"t\": 0.8, \"action\": \"save\"}\n"
      "{\"t\": 0.3, \"action\": \"discard\"}\n"
      "{\"t\": 0.5, \"axis\": \"roll\", \"value\": 1}\n"
      "{\"t\": 0.7, \"action\": \"save\"}\n");
  ScriptedOptions o;
  o.task = "pick_place";
  o.seed = 11;
  o.image_width = o.image_height = 32;
  o.out = dir / "a.h5";
  const ScriptedResult r = run_script(o, events);
  EXPECT_EQ(r.saved, 2);
  EXPECT_EQ(r.discarded, 1);
  o.out = dir / "b.h5";
  run_script(o, events);
  const data::DatasetReader a(dir / "a.h5"), b(dir / "b.h5");
  ASSERT_EQ(a.info().num_demos, 2);
  const data::Episode first = a.episode(0), second = a.episode(1);
  EXPECT_EQ(first.source, "teleop");
  EXPECT_EQ(first.seed, 11u);
  EXPECT_EQ(second.seed, 13u);  // the discarded episode had seed 12
  EXPECT_EQ(first.length(), 40);
  EXPECT_EQ(second.length(), 35);
  EXPECT_EQ(first.qpos, b.episode(0).qpos);
  EXPECT_EQ(second.actions, b.episode(1).actions);
  EXPECT_EQ(first.rgb, b.episode(0).rgb);
  EXPECT_LT(first.actions.back()[robot::kGripper], first.actions.front()[robot::kGripper] - 0.03);  // it closed
  EXPECT_EQ(a.info().visible_labels.size(), first.visible.front().size());
  // An existing output needs --force; a script that saves nothing is an error.
  EXPECT_THROW(run_script(o, events), std::runtime_error);
  o.out = dir / "c.h5";
  EXPECT_THROW(run_script(o, script("{\"t\": 0.1, \"action\": \"quit\"}\n")), std::runtime_error);
  EXPECT_FALSE(std::filesystem::exists(dir / "c.h5"));
}

}  // namespace
}  // namespace lookat::teleop
