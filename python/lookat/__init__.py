"""lookat from Python: the dual-arm robot of the active-perception study, its
End-Effector and Look-At IK, and the seven state-action spaces, bound from the
C++ library (no logic of its own here).

    import numpy as np, lookat
    robot = lookat.Robot()
    pose = robot.fk(robot.home)                 # T_world_tcp, T_world_cam (4x4), J_tcp, J_cam (6x8)
    solver = lookat.ik.LookAtSolver(robot)
    answer = solver.solve(p_m, R_m, p_v, q_start=robot.home)
    x = lookat.spaces.encode("L_E", robot.home)  # (10,)
    env = lookat.make_env("pick_place", space="L_E", obs="image")  # the Gymnasium API
    obs, info = env.reset(seed=0)
"""

from ._lookat import CONFIG_DIM, EnvCore, Robot, VectorEnvCore, ik, spaces
from .env import LookatEnv, LookatVectorEnv, make_env, make_vec_env

__all__ = ["CONFIG_DIM", "EnvCore", "LookatEnv", "LookatVectorEnv", "Robot", "VectorEnvCore", "ik", "make_env",
           "make_vec_env", "spaces"]
