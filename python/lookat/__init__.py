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

`import lookat` loads no libtorch, so it sits beside a user's own torch. lookat.Policy
(the C++ policy) loads the extension lookat._lookat_policy, on Debian's libtorch 1.13,
when first asked for, and raises TorchConflictError where another libtorch (PyPI's
torch) is in the process, or would be imported after it.
"""

from ._lookat import (CONFIG_DIM, MAX_SEED, DatasetCore, EnvCore, ExpertCore, Robot, VectorEnvCore, ik,
                      rollout_noise_seed, spaces)
from .data import Dataset, Expert, Policy, evaluate
from . import native_policy
from .native_policy import TorchConflictError
from .env import ConcurrentUseError, EnvClosedError, LookatEnv, LookatVectorEnv, make_env, make_vec_env
from . import gym

try:  # gymnasium.make("lookat/PickPlace-L_E-v0") wherever gymnasium is installed
    import gymnasium as _gymnasium
except ImportError:
    _gymnasium = None
if _gymnasium is not None:
    gym.register(_gymnasium)

VectorEnv = LookatVectorEnv  # VectorEnv(task, num_envs, space=..., threads=...): make_vec_env's class


def __getattr__(name):
    if name == "PolicyCore":  # the C++ policy's class: loading it loads libtorch
        return native_policy.extension().PolicyCore
    raise AttributeError(f"module 'lookat' has no attribute {name!r}")

__all__ = ["CONFIG_DIM", "MAX_SEED", "ConcurrentUseError", "Dataset", "EnvClosedError", "DatasetCore", "EnvCore", "Expert", "ExpertCore", "LookatEnv", "LookatVectorEnv",
           "Policy", "Robot", "TorchConflictError", "VectorEnv", "VectorEnvCore", "evaluate", "gym", "ik", "make_env", "make_vec_env",
           "rollout_noise_seed", "spaces"]
