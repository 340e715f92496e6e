"""lookat's environments checked by Gymnasium itself: check_env on every task x
observation mode in a look-at and an end-effector space, the registered ids
through gymnasium.make and gymnasium.make_vec, and render()."""
import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import lookat

TASKS = lookat._lookat.task_names()


@pytest.mark.parametrize("space", ["L_E", "E_E"])
@pytest.mark.parametrize("obs", ["image", "privileged", "visible"])
@pytest.mark.parametrize("task", TASKS)
def test_check_env_passes(task, space, obs):
    env = gymnasium.make(lookat.gym.env_id(task, space), obs=obs)
    assert isinstance(env.unwrapped, gymnasium.Env)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped)  # raises on any failed check; with render_mode rgb_array, render's checks too
    # The warnings left are advice, not failed checks: the observations' Boxes are unbounded (agent_pos,
    # the objects' state: lookat has no bounds to give them), and the action Box is not normalised to
    # [-1, 1] (its numbers are the space's own: metres, radians, the gripper's width).
    expected = ("observation space maximum value is infinity", "observation space minimum value is -infinity",
                "we recommend using a symmetric and normalized space")
    messages = {str(w.message) for w in caught}
    unexpected = [m for m in messages if not any(e in m for e in expected)]
    assert unexpected == [], unexpected
    print(f"{task} {space} {obs}: check_env passed; warnings: {len(messages)} of the {len(expected)} expected")


def test_ids_are_registered_on_import_and_make_vec_uses_lookats_vector_env():
    ids = [i for i in gymnasium.registry if i.startswith("lookat/")]
    assert len(ids) == len(TASKS) * len(lookat.spaces.names())
    vec = gymnasium.make_vec("lookat/Microwave-L_AA-v0", num_envs=3, vectorization_mode="vector_entry_point",
                             obs="privileged")
    assert isinstance(vec, gymnasium.vector.VectorEnv) and isinstance(vec, lookat.LookatVectorEnv)
    assert vec.metadata["autoreset_mode"] == gymnasium.vector.AutoresetMode.NEXT_STEP
    obs, info = vec.reset(seed=10)
    dim = lookat.spaces.by_name("L_AA").dim
    assert obs in vec.observation_space and obs["agent_pos"].shape == (3, dim)
    assert vec.single_observation_space["agent_pos"].shape == (dim,)
    obs, reward, terminated, truncated, info = vec.step(vec.action_space.sample())
    assert obs in vec.observation_space and reward.shape == (3,)
    assert list(info["seed"]) == [10, 11, 12]


def test_render_gives_the_overview_at_the_policy_rate():
    env = gymnasium.make("lookat/PickPlace-L_E-v0", obs="privileged", frame_stride=5)
    env.reset(seed=1)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.shape == (256, 256, 3) and frame.std() > 0
    assert env.metadata["render_fps"] == 50 / 5
