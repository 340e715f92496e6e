"""lookat's scene in PyPI's MuJoCo: it loads, and its TCP and camera frames
agree with lookat.Robot.fk at the home pose and at 20 random poses."""
import mujoco
import numpy as np

import lookat


def test_pypi_mujoco_loads_the_scene_and_agrees_with_lookats_fk():
    robot = lookat.Robot()
    model = mujoco.MjModel.from_xml_string(robot.mjcf())
    data = mujoco.MjData(model)
    assert int(mujoco.mj_version()) >= 300, mujoco.__version__  # not Debian's 2.2.2
    rng = np.random.default_rng(11)
    poses = [robot.home] + [rng.uniform(robot.lower, robot.upper) for _ in range(20)]
    worst = 0.0
    for q in poses:
        mujoco.mj_resetData(model, data)
        for i, name in enumerate(lookat.Robot.joint_names[:-1]):  # the gripper's width is not a scene joint
            data.qpos[model.jnt_qposadr[model.joint(name).id]] = q[i]
        mujoco.mj_kinematics(model, data)
        fk = robot.fk(q)
        for site, T in (("tcp", fk["T_world_tcp"]), ("camera", fk["T_world_cam"])):
            s = data.site(site)
            worst = max(worst, np.abs(s.xpos - T[:3, 3]).max(), np.abs(s.xmat.reshape(3, 3) - T[:3, :3]).max())
    assert worst < 1e-6, f"PyPI MuJoCo {mujoco.__version__} and lookat's FK differ by {worst}"
    print(f"MuJoCo {mujoco.__version__}: largest difference {worst:.2e} over {len(poses)} poses")
