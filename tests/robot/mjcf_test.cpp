// The generated MJCF, loaded by MuJoCo, must have exactly the analytic FK.
#include "robot/mjcf.h"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cstring>
#include <memory>
#include <random>

#include "robot/kinematics.h"

namespace lookat::robot {
namespace {

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};

std::unique_ptr<mjModel, ModelDeleter> load(const std::string& xml) {
  char error[1000] = "";
  mjVFS vfs;
  mj_defaultVFS(&vfs);
  mj_makeEmptyFileVFS(&vfs, "scene.xml", static_cast<int>(xml.size()));
  const int index = mj_findFileVFS(&vfs, "scene.xml");
  std::memcpy(vfs.filedata[index], xml.data(), xml.size());
  mjModel* m = mj_loadXML("scene.xml", &vfs, error, sizeof error);
  mj_deleteVFS(&vfs);
  EXPECT_NE(m, nullptr) << error;
  return std::unique_ptr<mjModel, ModelDeleter>(m);
}

Mat3 mat_of(const mjtNum* xmat) {
  Mat3 R;
  for (int r = 0; r < 3; ++r)
    for (int col = 0; col < 3; ++col) R(r, col) = xmat[3 * r + col];
  return R;
}

TEST(Mjcf, LoadsWithAllJointsActuatorsAndNames) {
  const RobotModel& model = default_model();
  auto m = load(mjcf::scene_xml(model));
  ASSERT_TRUE(m);
  EXPECT_EQ(m->nu, kConfigDim);
  for (int i = 0; i < kConfigDim - 1; ++i) {
    const int id = mj_name2id(m.get(), mjOBJ_JOINT, std::string(joint_name(i)).c_str());
    ASSERT_GE(id, 0) << joint_name(i);
    EXPECT_NEAR(m->jnt_range[2 * id], model.lower[i], 1e-12);
    EXPECT_NEAR(m->jnt_range[2 * id + 1], model.upper[i], 1e-12);
  }
  EXPECT_GE(mj_name2id(m.get(), mjOBJ_CAMERA, std::string(mjcf::kEgoCamera).c_str()), 0);
  EXPECT_GE(mj_name2id(m.get(), mjOBJ_CAMERA, std::string(mjcf::kOverviewCamera).c_str()), 0);
  const int cam = mj_name2id(m.get(), mjOBJ_CAMERA, std::string(mjcf::kEgoCamera).c_str());
  EXPECT_NEAR(m->cam_fovy[cam], 57.0, 1e-12);
}

TEST(Mjcf, FkMatchesMujocoAtRandomConfigurations) {
  const RobotModel& model = default_model();
  auto m = load(mjcf::scene_xml(model));
  ASSERT_TRUE(m);
  std::unique_ptr<mjData, DataDeleter> d(mj_makeData(m.get()));
  const int tcp = mj_name2id(m.get(), mjOBJ_SITE, std::string(mjcf::kTcpSite).c_str());
  const int cam_site = mj_name2id(m.get(), mjOBJ_SITE, std::string(mjcf::kCameraSite).c_str());
  const int cam = mj_name2id(m.get(), mjOBJ_CAMERA, std::string(mjcf::kEgoCamera).c_str());
  ASSERT_GE(tcp, 0);
  ASSERT_GE(cam_site, 0);
  std::mt19937 rng(3);
  for (int trial = 0; trial < 50; ++trial) {
    Config c;
    for (int i = 0; i < kConfigDim; ++i) {
      c[i] = std::uniform_real_distribution<double>(model.lower[i], model.upper[i])(rng);
    }
    mj_resetData(m.get(), d.get());
    for (int i = 0; i < kConfigDim - 1; ++i) {
      const int id = mj_name2id(m.get(), mjOBJ_JOINT, std::string(joint_name(i)).c_str());
      d->qpos[m->jnt_qposadr[id]] = c[i];
    }
    mj_kinematics(m.get(), d.get());
    mj_camlight(m.get(), d.get());
    const Kinematics k = forward_kinematics(model, c);
    const Vec3 p_tcp(d->site_xpos + 3 * tcp);
    const Vec3 p_cam(d->site_xpos + 3 * cam_site);
    EXPECT_LT((p_tcp - k.tcp.p_world).norm(), 1e-9);
    EXPECT_LT((mat_of(d->site_xmat + 9 * tcp) - k.tcp.R_world).norm(), 1e-9);
    EXPECT_LT((p_cam - k.camera.p_world).norm(), 1e-9);
    EXPECT_LT((mat_of(d->site_xmat + 9 * cam_site) - k.camera.R_world).norm(), 1e-9);
    // MuJoCo's camera looks along its -z: that must be the camera frame's +z.
    const Mat3 R_cam = mat_of(d->cam_xmat + 9 * cam);
    EXPECT_LT((-R_cam.col(2) - k.camera.R_world.col(2)).norm(), 1e-9);
    EXPECT_LT((R_cam.col(0) - k.camera.R_world.col(1)).norm(), 1e-9);  // image right
    // Every link frame, both arms.
    for (Arm arm : {Arm::manipulation, Arm::viewpoint}) {
      const LinkFrames frames = link_frames(model, arm, c.segment<kArmDofs>(arm_offset(arm)));
      for (int i = 1; i <= 7; ++i) {
        const std::string name = mjcf::frame_body_name(arm, i);
        const int body = mj_name2id(m.get(), mjOBJ_BODY, name.c_str());
        ASSERT_GE(body, 0) << name;
        EXPECT_LT((Vec3(d->xpos + 3 * body) - frames.p_world[i]).norm(), 1e-9) << name;
        EXPECT_LT((mat_of(d->xmat + 9 * body) - frames.R_world[i]).norm(), 1e-9) << name;
      }
    }
  }
}

TEST(Mjcf, ExtrasAreSplicedIn) {
  mjcf::SceneExtras extras;
  extras.worldbody = "<body name=\"cube\" pos=\"0 0 0.03\"><freejoint/><geom type=\"box\" size=\"0.025 0.025 0.025\"/></body>\n";
  auto m = load(mjcf::scene_xml(default_model(), extras));
  ASSERT_TRUE(m);
  EXPECT_GE(mj_name2id(m.get(), mjOBJ_BODY, "cube"), 0);
}

}  // namespace
}  // namespace lookat::robot
