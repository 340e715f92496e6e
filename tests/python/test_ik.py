"""lookat.ik: End-Effector and Look-At IK reach targets taken from FK, alone and in batches on several threads."""
import threading
import time

import numpy as np
import pytest

import lookat


def targets(robot, qs):
    poses = [robot.fk(q) for q in qs]
    p_m = np.array([p["T_world_tcp"][:3, 3] for p in poses])
    R_m = np.array([p["T_world_tcp"][:3, :3] for p in poses])
    p_v = np.array([p["T_world_cam"][:3, 3] for p in poses])
    return p_m, R_m, p_v


def test_lookat_ik_reaches_its_target(robot, reachable):
    solver = lookat.ik.LookAtSolver(robot)
    p_m, R_m, p_v = targets(robot, reachable)
    for i in range(len(reachable)):
        answer = solver.solve(p_m[i], R_m[i], p_v[i], q_start=robot.home)
        assert answer["status"] == "converged", answer
        reached = robot.fk(answer["q"])
        np.testing.assert_allclose(reached["T_world_tcp"][:3, 3], p_m[i], atol=2e-4)
        np.testing.assert_allclose(reached["T_world_cam"][:3, 3], p_v[i], atol=2e-4)
        assert robot.within_limits(answer["q"], 1e-9)


def test_ee_ik_reaches_the_camera_orientation_too(robot, reachable):
    solver = lookat.ik.EESolver(robot)
    q = reachable[1]
    pose = robot.fk(q)
    R_v = pose["T_world_cam"][:3, :3]  # the camera frame: z the optical axis
    answer = solver.solve(pose["T_world_tcp"][:3, 3], pose["T_world_tcp"][:3, :3], pose["T_world_cam"][:3, 3], R_v,
                          q_start=robot.home)
    assert answer["status"] == "converged", answer
    assert answer["cam_rot_err_rad"] < 1e-3
    np.testing.assert_allclose(robot.fk(answer["q"])["T_world_cam"][:3, :3], pose["T_world_cam"][:3, :3], atol=2e-3)


def test_the_tcp_constrained_formulation_holds_the_tcp_and_names_the_miss(robot, reachable):
    solver = lookat.ik.LookAtSolver(robot, restarts=4, formulation="tcp_constrained")
    assert "tcp_constrained" in repr(solver)
    p_m, R_m, p_v = targets(robot, reachable)
    answer = solver.solve(p_m[0], R_m[0], np.array([0.0, 0.0, 3.0]), q_start=robot.home)  # camera out of reach
    assert answer["status"] == "camera_unreachable", answer
    assert answer["pos_err_m"] < 1e-4 and answer["rot_err_rad"] < 1e-3
    assert solver.solve(p_m[0], R_m[0], p_m[0], q_start=robot.home)["status"] == "camera_at_target"
    assert solver.solve(p_m[1], R_m[1], p_v[1], q_start=robot.home)["status"] == "converged"
    with pytest.raises(ValueError, match="weighted or tcp_constrained"):
        lookat.ik.EESolver(robot, formulation="strict")


def test_a_batch_is_the_same_on_any_number_of_threads(robot, reachable):
    solver = lookat.ik.LookAtSolver(robot, restarts=4)
    p_m, R_m, p_v = targets(robot, reachable)
    q1, status1 = solver.solve_batch(p_m, R_m, p_v, robot.home, threads=1)
    q2, status2 = solver.solve_batch(p_m, R_m, p_v, robot.home, threads=2)
    assert q1.shape == (len(reachable), 17)
    assert status1 == status2 and status1.count("converged") == len(reachable)
    np.testing.assert_array_equal(q1, q2)
    one = solver.solve(p_m[2], R_m[2], p_v[2], q_start=robot.home)
    np.testing.assert_array_equal(one["q"], q1[2])
    with pytest.raises(ValueError, match="disagree"):
        solver.solve_batch(p_m, R_m[:2], p_v, robot.home)


def test_the_gil_is_released_while_it_solves(robot, reachable):
    # A Python thread keeps counting while a long batch solves in another.
    solver = lookat.ik.LookAtSolver(robot, restarts=0)
    p_m, R_m, p_v = targets(robot, reachable * 40)
    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    counter = threading.Thread(target=count)
    counter.start()
    start = time.perf_counter()
    solver.solve_batch(p_m, R_m, p_v, robot.home, threads=1)
    elapsed = time.perf_counter() - start
    done.set()
    counter.join()
    during = [t for t in ticks if start < t < start + elapsed]
    assert elapsed > 0.02
    assert len(during) >= 5, f"{len(during)} ticks in {elapsed:.3f} s: the GIL was held"


def test_a_robot_with_another_camera_mount_solves_for_that_mount(robot, reachable):
    other = robot.copy()
    other.p_flange_cam = robot.p_flange_cam + np.array([0.0, 0.0, 0.04])
    p_m, R_m, p_v = targets(robot, reachable[:1])
    answer = lookat.ik.LookAtSolver(other).solve(p_m[0], R_m[0], p_v[0], q_start=robot.home)
    assert answer["status"] == "converged"
    np.testing.assert_allclose(other.fk(answer["q"])["T_world_cam"][:3, 3], p_v[0], atol=2e-4)
    assert np.linalg.norm(robot.fk(answer["q"])["T_world_cam"][:3, 3] - p_v[0]) == pytest.approx(0.04, abs=1e-3)


def test_a_matrix_that_is_no_rotation_is_refused_not_solved(robot):
    T = robot.fk(robot.home)["T_world_tcp"]
    p_v = robot.fk(robot.home)["T_world_cam"][:3, 3]
    solver = lookat.ik.LookAtSolver(robot)
    for bad in (T[:3, :3] * 2.0, np.diag([1.0, 1.0, -1.0]), np.ones((3, 3))):
        with pytest.raises(ValueError, match="R_m is no rotation matrix"):
            solver.solve(T[:3, 3], bad, p_v, q_start=robot.home)
    batch = np.stack([T[:3, :3], T[:3, :3] * 2.0])
    with pytest.raises(ValueError, match=r"R_m\[1\] is no rotation matrix"):
        solver.solve_batch(np.stack([T[:3, 3]] * 2), batch, p_v, robot.home)
    assert solver.solve(T[:3, 3], T[:3, :3], p_v, q_start=robot.home)["status"] in ("converged", "not_converged")
