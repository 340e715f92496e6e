"""lookat.make_env: a task with the Gymnasium API, stepped with actions of a space."""
import numpy as np
import pytest

import lookat


def test_reset_gives_the_observation_a_policy_sees():
    env = lookat.make_env("pick_place", space="L_E", obs="image", image_size=32)
    obs, info = env.reset(seed=3)
    assert set(obs) == {"agent_pos", "pixels"}  # LeRobot's gym_aloha convention
    assert obs["agent_pos"].shape == (10,) and obs["agent_pos"].dtype == np.float64
    assert obs["pixels"]["ego"].shape == (32, 32, 3) and obs["pixels"]["ego"].dtype == np.uint8
    assert env.observation_space.contains(obs)
    assert info["is_success"] is False and info["steps"] == 0 and info["seed"] == 3
    assert isinstance(info["target_in_view"], bool)
    np.testing.assert_allclose(obs["agent_pos"], lookat.spaces.encode("L_E", info["qpos"]), atol=1e-12)
    again, _ = lookat.make_env("pick_place", space="L_E", obs="image", image_size=32).reset(seed=3)
    np.testing.assert_array_equal(again["pixels"]["ego"], obs["pixels"]["ego"])


def test_seeds_place_the_objects_and_follow_each_other():
    env = lookat.make_env("pick_place", space="C", obs="privileged", seed=10)
    a, info_a = env.reset()
    b, info_b = env.reset()
    assert (info_a["seed"], info_b["seed"]) == (10, 11)
    assert set(a) == {"agent_pos", "environment_state"}
    assert a["agent_pos"].shape == (17,) and len(a["environment_state"]) == env.core.state_dim - 17
    assert env.observation_space.contains(a)
    assert not np.array_equal(a["environment_state"], b["environment_state"])  # the cube lies elsewhere
    assert info_a["target_in_view"] is None  # privileged: no camera
    c, _ = env.reset(seed=10)
    np.testing.assert_array_equal(a["environment_state"], c["environment_state"])


def test_holding_still_keeps_the_robot_and_truncates_at_max_steps():
    env = lookat.make_env("microwave", space="L_E", obs="privileged", max_steps=6, frame_stride=3)
    obs, _ = env.reset(seed=1)
    hold = obs["agent_pos"]  # where the robot starts, in L_E
    assert env.action_space.contains(hold)
    obs1, reward, terminated, truncated, info = env.step(hold)
    assert info["steps"] == 3 and reward == 0.0 and not terminated and not truncated
    obs2, reward, terminated, truncated, info = env.step(hold)
    assert truncated and not terminated and info["steps"] == 6
    # The gripper stays (the camera may turn to look at it: Look-At IK aims it anew).
    gripper = [0, 1, 2, 3, 4, 5, 9]
    np.testing.assert_allclose(obs2["agent_pos"][gripper], hold[gripper], atol=5e-3)


def test_bad_actions_and_choices_are_named():
    env = lookat.make_env("pick_place", space="L_E", obs="image", image_size=32)
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"action must be a float64 array of shape \(10,\)"):
        env.step(np.zeros(7))
    with pytest.raises(ValueError, match="obs must be image or privileged or visible"):
        lookat.make_env("pick_place", obs="pixels")
    with pytest.raises(ValueError, match="ego"):
        lookat.make_env("pick_place", space="L_E", camera="static:overview")
    with pytest.raises(ValueError):
        lookat.make_env("stack_cups")


def test_render_shows_the_scene():
    env = lookat.make_env("pick_place", space="L_E", obs="privileged")
    env.reset(seed=2)
    frame = env.render()
    assert frame.shape == (256, 256, 3) and frame.dtype == np.uint8
    assert frame.std() > 10 and len(np.unique(frame.reshape(-1, 3), axis=0)) > 50


def test_a_vector_env_steps_as_its_single_envs_do_on_any_number_of_threads():
    kwargs = dict(space="L_E", obs="image", image_size=24, max_steps=4, frame_stride=2)
    runs = []
    for threads in (1, 3):
        venv = lookat.make_vec_env("pick_place", 3, threads=threads, **kwargs)
        obs, info = venv.reset(seed=5)
        assert obs["agent_pos"].shape == (3, 10) and obs["pixels"]["ego"].shape == (3, 24, 24, 3)
        assert venv.observation_space.contains(obs)
        assert list(info["seed"]) == [5, 6, 7]
        hold = obs["agent_pos"].copy()
        history = [obs["pixels"]["ego"]]
        for _ in range(3):  # the third step resets the truncated episodes
            obs, rewards, terminated, truncated, info = venv.step(hold)
            history.append(obs["pixels"]["ego"])  # a new array each step: no copy needed
        runs.append((history, info))
    for a, b in zip(runs[0][0], runs[1][0]):
        np.testing.assert_array_equal(a, b)
    info = runs[0][1]
    assert list(info["seed"]) == [8, 9, 10] and list(info["steps"]) == [0, 0, 0]  # new episodes: seed + num_envs
    single = lookat.make_env("pick_place", **kwargs)
    first, _ = single.reset(seed=6)
    np.testing.assert_array_equal(runs[0][0][0][1], first["pixels"]["ego"])
    with pytest.raises(ValueError, match=r"shape \(3, 10\)"):
        lookat.make_vec_env("pick_place", 3, **kwargs).step(np.zeros((2, 10)))


@pytest.mark.parametrize("make, message", [
    (lambda: lookat.make_env("pick_place", space="X"), "unknown space 'X'; choose one of C, E_E"),
    (lambda: lookat.make_env("pick_place", camera="nose"), "unknown camera 'nose'; choose one of ego"),
    (lambda: lookat.make_env("cook"), "unknown task 'cook'; choose one of pick_place"),
    (lambda: lookat.make_env("pick_place", image_size=3), r"image_size must be within \[8, 1024\]"),
    (lambda: lookat.Robot().fk(np.full(17, np.nan)), "q must be finite, got nan at index 0"),
    (lambda: lookat.spaces.encode("L_E", np.zeros(5)), r"q must be a float64 array of shape \(17,\)"),
    (lambda: lookat.make_vec_env("microwave", 2, obs="privileged").step(np.full((2, 10), np.inf)),
     "actions must be finite"),
])
def test_bad_input_raises_a_value_error_that_names_it(make, message):
    with pytest.raises(ValueError, match=message):
        make()


def test_a_reset_without_a_seed_draws_one_outside_every_seed_range_lookat_uses():
    env = lookat.make_env("microwave", space="L_AA", obs="privileged")
    _, first = env.reset()
    _, second = env.reset()
    assert 2**40 <= first["seed"] < 2**53
    assert second["seed"] == first["seed"] + 1  # then the next, as after a seeded reset
    vec = lookat.make_vec_env("microwave", 2, space="L_AA", obs="privileged")
    _, info = vec.reset()
    assert np.all(info["seed"] >= 2**40)


@pytest.mark.parametrize("seed, error, message", [
    (-1, ValueError, r"\[0, 2\*\*53 - 1\]"), (2**53, ValueError, r"\[0, 2\*\*53 - 1\]"),
    (1.5, TypeError, "must be an int"), (True, TypeError, "must be an int"), ("7", TypeError, "must be an int")])
def test_a_seed_outside_the_limits_or_not_an_int_is_named(seed, error, message):
    env = lookat.make_env("microwave", space="L_AA", obs="privileged")
    with pytest.raises(error, match=message):
        env.reset(seed=seed)
    with pytest.raises(error, match=message):
        lookat.make_vec_env("microwave", 2, space="L_AA", obs="privileged").reset(seed=seed)


def test_an_unsupported_render_mode_is_refused_with_the_modes():
    with pytest.raises(ValueError, match=r"render_mode 'human'.*\['rgb_array'\]"):
        lookat.make_env("pick_place", render_mode="human")
    assert lookat.make_env("pick_place", obs="privileged", render_mode=None).render() is None


def test_an_env_used_after_close_raises_env_closed_error():
    env = lookat.make_env("microwave", space="L_AA", obs="privileged")
    env.reset(seed=1)
    env.close()
    with pytest.raises(lookat.EnvClosedError, match="closed"):
        env.step(env.action_space.sample())
    vec = lookat.make_vec_env("microwave", 2, space="L_AA", obs="privileged")
    vec.close()
    with pytest.raises(lookat.EnvClosedError):
        vec.reset(seed=1)


def test_a_second_thread_inside_an_env_raises_concurrent_use_error_not_a_crash():
    import threading

    env = lookat.make_env("pick_place", space="L_E", obs="privileged")
    env.reset(seed=2)
    action = env.observation_space["agent_pos"].sample() * 0 + env.reset(seed=2)[0]["agent_pos"]
    errors, stop = [], threading.Event()

    def stepping():
        while not stop.is_set():
            try:
                env.step(action)
            except lookat.ConcurrentUseError as e:
                errors.append(e)

    threads = [threading.Thread(target=stepping) for _ in range(2)]
    for t in threads:
        t.start()
    for _ in range(200):
        if errors:
            break
        threading.Event().wait(0.01)
    stop.set()
    for t in threads:
        t.join()
    assert errors, "two threads stepped one environment at once without a ConcurrentUseError"
    assert "another thread" in str(errors[0])


def test_an_image_env_renders_from_whichever_thread_calls_it():
    from concurrent.futures import ThreadPoolExecutor

    env = lookat.make_env("pick_place", space="L_E", obs="image")
    obs, _ = env.reset(seed=9)  # first frame on this thread
    with ThreadPoolExecutor(max_workers=2) as pool:
        # then one step on each of two pool threads in turn, and back here
        for _ in range(4):
            obs, *_ = pool.submit(env.step, obs["agent_pos"]).result()
    obs, *_ = env.step(obs["agent_pos"])
    assert obs["pixels"]["ego"].std() > 0
    twin = lookat.make_env("pick_place", space="L_E", obs="image")
    twin_obs, _ = twin.reset(seed=9)
    for _ in range(5):
        twin_obs, *_ = twin.step(twin_obs["agent_pos"])
    np.testing.assert_array_equal(obs["pixels"]["ego"], twin_obs["pixels"]["ego"])  # the thread changes nothing
