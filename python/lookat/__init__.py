"""lookat from Python: the dual-arm robot of the active-perception study, its
End-Effector and Look-At IK, the seven state-action spaces, its tasks as
Gymnasium environments, its scripted expert, its datasets and its trained
policies, bound from the C++ library (no logic of its own here).

    import numpy as np, lookat
    robot = lookat.Robot()
    pose = robot.fk(robot.home)                  # T_world_tcp, T_world_cam (4x4), J_tcp, J_cam (6x8)
    answer = lookat.ik.LookAtSolver(robot).solve(p_m, R_m, p_v, q_start=robot.home)
    x = lookat.spaces.encode("L_E", robot.home)   # (10,)
    env = lookat.make_env("pick_place", space="L_E", obs="image")   # the Gymnasium API
    obs, info = env.reset(seed=0)                 # {"agent_pos": (10,), "pixels": {"ego": (96, 96, 3)}}
    policy = lookat.Policy.load("policies/pick_place_L_E")
    result = lookat.evaluate(policy, seeds=range(1000000, 1000050))   # what lookat eval reports

Importing torch first or after lookat works either way: both load Debian's libtorch.
"""

from ._lookat import CONFIG_DIM, DatasetCore, EnvCore, ExpertCore, PolicyCore, Robot, VectorEnvCore, ik, spaces
from .data import Dataset, Expert, Policy, evaluate
from .env import LookatEnv, LookatVectorEnv, make_env, make_vec_env
from . import gym

VectorEnv = LookatVectorEnv  # VectorEnv(task, num_envs, space=..., threads=...): make_vec_env's class

__all__ = ["CONFIG_DIM", "Dataset", "DatasetCore", "EnvCore", "Expert", "ExpertCore", "LookatEnv", "LookatVectorEnv",
           "Policy", "PolicyCore", "Robot", "VectorEnv", "VectorEnvCore", "evaluate", "gym", "ik", "make_env", "make_vec_env",
           "spaces"]
