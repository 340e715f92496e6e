"""lookat.Expert drives an environment as lookat collect does; lookat.Dataset reads collect's files."""
import os
import subprocess

import numpy as np
import pytest

import lookat


def collect(tmp_path, task, seed, camera="ego", size=32):
    binary = os.environ.get("LOOKAT_BIN")
    if not binary:
        pytest.skip("LOOKAT_BIN is not set (ctest sets it)")
    out = tmp_path / f"{task}.h5"
    subprocess.run([binary, "collect", "--task", task, "--episodes", "1", "--seed", str(seed), "--out", str(out),
                    "--image", f"{size}x{size}", "--camera", camera], check=True, capture_output=True, timeout=240)
    return lookat.Dataset(out)


def record(env, seed):
    """A demonstration recorded from Python: what collect stores, step by step."""
    expert = lookat.Expert(env)
    obs, info = expert.reset(seed=seed)
    qpos, actions, images = [], [], []
    while not expert.finished and info["steps"] < env.core.max_steps:
        qpos.append(info["qpos"])
        images.append(obs["pixels"][env.core.camera])
        command = expert.act()
        actions.append(command)
        obs, reward, terminated, truncated, info = env.step_command(command)
    return np.array(qpos), np.array(actions), np.array(images), info


@pytest.mark.parametrize("task", ["pick_place", "microwave"])
def test_a_demonstration_recorded_from_python_is_collects(tmp_path, task):
    data = collect(tmp_path, task, seed=4)
    assert len(data) == 1 and data.task == task and data.image_size == (32, 32)
    demo = data[0]
    env = lookat.make_env(task, space="C", obs="image", image_size=32)
    qpos, actions, images, info = record(env, demo["seed"])
    assert info["is_success"] and demo["success"]
    assert qpos.shape == demo["qpos"].shape and actions.shape == demo["actions"].shape
    np.testing.assert_array_equal(qpos, demo["qpos"])
    np.testing.assert_array_equal(actions, demo["actions"])
    np.testing.assert_array_equal(images, demo["images"])


def test_a_dataset_reads_as_arrays(tmp_path):
    data = collect(tmp_path, "pick_place", seed=2)
    demo = data.episode(0, images=False)
    steps = len(demo["qpos"])
    assert demo["images"] is None and demo["chunks"] is None and demo["source"] == "expert"
    assert demo["actions"].shape == (steps, 17) and demo["object"].shape == (steps, len(data.object_labels))
    assert demo["visible"].shape == (steps, len(data.visible_labels))
    assert data[0]["images"].shape == (steps, 32, 32, 3) and data[0]["images"].dtype == np.uint8
    assert '"env_name"' in data.env_args
    x = np.array([lookat.spaces.encode("L_E", q) for q in demo["qpos"]])  # any space from qpos
    assert x.shape == (steps, 10)
    with pytest.raises(IndexError, match="episode 1 is not in the dataset"):
        data.episode(1)
    with pytest.raises(FileNotFoundError, match="no dataset"):
        lookat.Dataset(tmp_path / "missing.h5")
    (tmp_path / "junk.h5").write_bytes(b"not hdf5")
    with pytest.raises(RuntimeError):
        lookat.Dataset(tmp_path / "junk.h5")


def test_the_expert_needs_a_plan_and_parks_the_camera_for_a_fixed_camera():
    env = lookat.make_env("pick_place", space="M_E", obs="image", camera="static:overview", image_size=24)
    expert = lookat.Expert(env)
    with pytest.raises(ValueError, match="no plan"):
        expert.act()
    obs, info = expert.reset(seed=1)
    start = info["qpos"].copy()
    for _ in range(150):  # 3 s: past the plan's first pause
        obs, *_, info = env.step_command(expert.act())
    view_arm = slice(8, 16)  # the viewpoint arm's rail and joints stay where reset put them
    np.testing.assert_allclose(info["qpos"][view_arm], start[view_arm], atol=1e-3)
    assert np.abs(info["qpos"][:8] - start[:8]).max() > 1e-3  # the gripper arm moved
    with pytest.raises(ValueError, match="command must be finite"):
        env.step_command(np.full(17, np.nan))


def test_dataset_indexing_takes_slices_and_names_an_index_outside_it(tmp_path):
    path = tmp_path / "d.h5"
    binary = __import__("os").environ.get("LOOKAT_BIN")
    if not binary:
        pytest.skip("LOOKAT_BIN is not set (ctest sets it)")
    __import__("subprocess").run([binary, "collect", "--task", "microwave", "--episodes", "3", "--out", str(path)],
                                 check=True, capture_output=True, timeout=300)
    data = lookat.Dataset(path)
    assert [e["seed"] for e in data[0:2]] == [data[0]["seed"], data[1]["seed"]]
    assert data[-1]["seed"] == data[2]["seed"]
    with pytest.raises(IndexError, match="episode -10 is outside the dataset's 3 episodes"):
        data[-10]
    with pytest.raises(IndexError, match="episode 3 is outside"):
        data[3]
    with pytest.raises(TypeError, match="int or a slice"):
        data[1.0]


def test_an_exported_policy_without_weights_raises_file_not_found(tmp_path):
    import shutil

    root = __import__("pathlib").Path(__file__).resolve().parents[2]
    shutil.copytree(root / "results" / "cpu" / "policies" / "microwave_L_AA", tmp_path / "p")
    (tmp_path / "p" / "weights.pt").unlink()
    with pytest.raises(FileNotFoundError, match="weights.pt: the exported policy has no weights"):
        lookat.Policy.load(tmp_path / "p")
