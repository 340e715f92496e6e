"""lookat.Robot: joint names, limits, forward kinematics and Jacobians, as the C++ library and the CLI give them."""
import json

import numpy as np
import pytest

import lookat
from conftest import lookat_cli


def test_joint_names_and_limits(robot):
    names = lookat.Robot.joint_names
    assert len(names) == lookat.CONFIG_DIM == 17
    assert names[0] == "manip_rail" and names[8] == "view_rail" and names[16] == "gripper"
    assert robot.lower.shape == robot.upper.shape == (17,)
    assert np.all(robot.lower < robot.upper)
    assert robot.within_limits(robot.home)
    assert not robot.within_limits(robot.upper + 0.1)
    assert robot.within_limits(robot.clamp(robot.upper + 0.1))


def test_fk_is_the_clis_fk(robot, reachable):
    answers = lookat_cli("fk", [json.dumps({"q": q.tolist()}) for q in reachable])
    for q, line in zip(reachable, answers):
        cli = json.loads(line)
        pose = robot.fk(q)
        T_tcp, T_cam = pose["T_world_tcp"], pose["T_world_cam"]
        assert T_tcp.shape == T_cam.shape == (4, 4)
        np.testing.assert_allclose(T_tcp[:3, 3], cli["p_m"], atol=1e-12)
        np.testing.assert_allclose(T_cam[:3, 3], cli["p_v"], atol=1e-12)
        np.testing.assert_allclose(T_tcp[:3, :3] @ T_tcp[:3, :3].T, np.eye(3), atol=1e-12)
        np.testing.assert_allclose(T_tcp[3], [0, 0, 0, 1])


def test_jacobians_match_finite_differences(robot, reachable):
    q = reachable[0]
    pose = robot.fk(q)
    assert pose["J_tcp"].shape == pose["J_cam"].shape == (6, 8)
    h = 1e-6
    for arm, key, frame, offset in [(0, "J_tcp", "T_world_tcp", 0), (1, "J_cam", "T_world_cam", 8)]:
        for j in range(8):
            dq = np.zeros(17)
            dq[offset + j] = h
            dp = (robot.fk(q + dq)[frame][:3, 3] - robot.fk(q - dq)[frame][:3, 3]) / (2 * h)
            np.testing.assert_allclose(pose[key][:3, j], dp, atol=1e-6, err_msg=f"{key} column {j}")


def test_bad_shapes_are_named(robot):
    with pytest.raises(ValueError, match=r"q must be a float64 array of shape \(17,\), got shape \(16\)"):
        robot.fk(np.zeros(16))
    with pytest.raises(ValueError, match=r"shape \(2, 17\)"):
        robot.fk(np.zeros((2, 17)))


def test_an_edited_robot_is_another_robot(robot):
    other = robot.copy()
    other.p_flange_cam = robot.p_flange_cam + np.array([0.0, 0.0, 0.05])
    assert np.allclose(robot.p_flange_cam, [0.07, 0.0, 0.05])  # the original is untouched
    moved = other.fk(robot.home)["T_world_cam"][:3, 3] - robot.fk(robot.home)["T_world_cam"][:3, 3]
    assert np.linalg.norm(moved) == pytest.approx(0.05, abs=1e-9)
    assert "p_flange_cam=[0.07, 0, 0.1]" in repr(other)
