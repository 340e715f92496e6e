// The teleoperation command layer and a scripted session, without a window.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "data/dataset.h"
#include "robot/kinematics.h"
#include "support/temp_dir.h"
#include "teleop/devices.h"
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
  sim::World world("pick_place", robot::default_model());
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

TEST(Teleop, TheCameraAxesMoveTheOffsetOrTheCameraItself) {
  sim::World world("pick_place", robot::default_model());
  ik::Solver solver(world.model());
  // Look-at: cam_z raises the offset, and the camera with it; it still looks at the gripper.
  Session lookat(world, solver, 3);
  Command c;
  c[Axis::cam_z] = 0.5;
  for (int i = 0; i < 40; ++i) lookat.step(c);  // 0.8 s at half speed: 0.06 m
  c[Axis::cam_z] = 0.0;
  for (int i = 0; i < 60; ++i) lookat.step(c);
  EXPECT_NEAR(lookat.camera_offset().z() - kCameraOffset.z(), 0.5 * kMaxLinearSpeed * 0.8, 1e-9);
  robot::Kinematics k = robot::forward_kinematics(world.model(), world.configuration());
  EXPECT_LT((k.camera.p_world - (k.tcp.p_world + lookat.camera_offset())).norm(), 0.03);
  EXPECT_GT((k.tcp.p_world - k.camera.p_world).normalized().dot(k.camera.R_world.col(2)), 0.99);
  // Manual: the camera moves and pans as told, the gripper stays.
  Session manual(world, solver, 3, Viewpoint::manual);
  const robot::Kinematics k0 = robot::forward_kinematics(world.model(), world.command());
  c = Command{};
  c[Axis::cam_y] = 1.0;
  c[Axis::cam_pan] = 0.5;
  for (int i = 0; i < 25; ++i) manual.step(c);  // 0.5 s: 0.075 m along y, 0.2 rad about z
  c = Command{};
  for (int i = 0; i < 75; ++i) manual.step(c);
  k = robot::forward_kinematics(world.model(), world.configuration());
  EXPECT_NEAR(k.camera.p_world.y() - k0.camera.p_world.y(), kMaxLinearSpeed * 0.5, 0.01);
  EXPECT_NEAR(k.camera.p_world.x(), k0.camera.p_world.x(), 0.01);
  const robot::Vec3 axis0 = k0.camera.R_world.col(2), axis1 = k.camera.R_world.col(2);
  const double pan = std::atan2(axis1.y(), axis1.x()) - std::atan2(axis0.y(), axis0.x());
  EXPECT_NEAR(pan, kMaxAngularSpeed * 0.5 * 0.5, 0.02);
  EXPECT_LT((k.tcp.p_world - k0.tcp.p_world).norm(), 0.01);
  EXPECT_THROW(parse_viewpoint("orbit"), std::invalid_argument);
}

TEST(Teleop, AMissingDeviceIsNamedWithTheOnesThereAre) {
  sim::World world("pick_place", robot::default_model());
  sim::Viewer window(world, sim::Viewer::Mode::offscreen, "", 128, 128);
  const std::vector<std::string> here = available_devices(true);
  ASSERT_FALSE(here.empty());
  EXPECT_EQ(here.front(), "keyboard");
  EXPECT_EQ(open_device("keyboard", window)->name(), "keyboard");
  for (const std::string device : {"gamepad", "spacemouse"}) {
    if (std::find(here.begin(), here.end(), device) != here.end()) continue;  // one is plugged in here
    try {
      open_device(device, window);
      ADD_FAILURE() << device << " opened though it is not available";
    } catch (const std::runtime_error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(device == "gamepad" ? "no gamepad: SDL2 finds no game controller" : "no SpaceMouse"),
                std::string::npos) << what;
      EXPECT_NE(what.find("available here: keyboard"), std::string::npos) << what;
    }
  }
  EXPECT_THROW(open_device("joystick", window), std::invalid_argument);
}

TEST(Teleop, AnInterruptedRecordingKeepsItsSavedEpisodesForRecover) {
  testing::TempDir dir;
  RecordOptions o;
  o.model = &robot::default_model();
  o.task = "pick_place";
  o.seed = 5;
  o.image_width = o.image_height = 32;
  o.out = dir / "take.h5";
  sim::World world(o.task, robot::default_model(), sim::WorldSettings{32, 32, false});
  ScriptInput input(script("{\"t\": 0.2, \"action\": \"save\"}\n{\"t\": 0.3, \"action\": \"save\"}\n"
                           "{\"t\": 5, \"action\": \"save\"}\n"));
  // Stopped (as by a closed window or Ctrl-C) during the third episode: the two saved are merged.
  long steps = 0;
  const RecordProgress p = record(world, o, input, [&](const RecordProgress&) { return ++steps < 10 + 15 + 5; });
  EXPECT_EQ(p.saved, 2);
  ASSERT_EQ(data::DatasetReader(o.out).info().num_demos, 2);
  EXPECT_EQ(data::DatasetReader(o.out).episode(1).seed, 6u);
  // Saved parts a crash left behind are refused until recovered.
  const auto parts = parts_folder(dir / "crashed.h5");
  std::filesystem::create_directories(parts);
  std::filesystem::copy_file(dir / "take.h5", parts / "unrelated.txt");
  data::write_episode_file(parts / "episode_0.h5", data::DatasetReader(o.out).episode(0));
  o.out = dir / "crashed.h5";
  ScriptInput again(script("{\"t\": 0.2, \"action\": \"save\"}\n"));
  try {
    record(world, o, again);
    ADD_FAILURE() << "a folder of saved parts was overwritten";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("holds 1 saved episode(s) of a recording that did not finish"),
              std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--recover"), std::string::npos) << e.what();
  }
  EXPECT_EQ(recover(o), 1);
  EXPECT_EQ(data::DatasetReader(o.out).episode(0).qpos, data::DatasetReader(dir / "take.h5").episode(0).qpos);
  EXPECT_FALSE(std::filesystem::exists(parts));
  EXPECT_THROW(recover(o), std::runtime_error);  // exists, and nothing left to recover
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
  RecordOptions o;
  o.model = &robot::default_model();
  o.task = "pick_place";
  o.seed = 11;
  o.image_width = o.image_height = 32;
  o.out = dir / "a.h5";
  const RecordProgress r = run_script(o, events);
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
