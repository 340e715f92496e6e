"""lookat.Policy and lookat.evaluate: a shipped policy evaluated from Python as lookat eval evaluates it."""
import csv
import os
import pathlib
import subprocess

import numpy as np
import pytest

import lookat

ROOT = pathlib.Path(__file__).resolve().parents[2]
# Two policies the first cpu study shipped (format 1), kept as fixtures so that a rerun of
# the study may ship others.
SHIPPED = ROOT / "tests" / "fixtures" / "format1_policies"


def lookat_eval(policy, first_seed, episodes, out):
    binary = os.environ.get("LOOKAT_BIN")
    if not binary:
        pytest.skip("LOOKAT_BIN is not set (ctest sets it)")
    subprocess.run([binary, "eval", str(policy), "--seed", str(first_seed), "--episodes", str(episodes),
                    "--workers", "2", "--out", str(out)], check=True, capture_output=True, timeout=600)
    with open(out / "rollouts.csv") as f:
        return {int(r["seed"]): (r["success"] == "1", int(r["steps"])) for r in csv.DictReader(f)}


def test_a_shipped_policy_evaluates_as_lookat_eval_does(tmp_path):
    path = SHIPPED / "microwave_L_AA"
    policy = lookat.Policy.load(path)
    assert (policy.task, policy.space, policy.obs, policy.camera) == ("microwave", "L_AA", "image", "ego")
    seeds = list(range(2000000, 2000003))
    result = lookat.evaluate(policy, seeds, workers=2)
    expected = lookat_eval(path, seeds[0], len(seeds), tmp_path / "eval")
    got = {r["seed"]: (r["success"], r["steps"]) for r in result["rollouts"]}
    assert got == expected
    assert result["episodes"] == 3 and 0 <= result["success_ci95"][0] <= result["success_rate"]
    assert 0.0 <= result["visible_fraction"] <= 1.0


def test_a_callable_given_the_noise_seed_reproduces_the_policys_own_evaluation():
    # The loaded policy wrapped in a function that predicts with the noise seed lookat eval
    # would give it: the same rollouts, seed by seed.
    policy = lookat.Policy.load(SHIPPED / "microwave_L_AA")
    seeds = [2000000, 2000001]
    given = []

    def wrapped(history, noise_seed):
        given.append(noise_seed)
        return policy.predict(history, noise_seeds=[noise_seed])

    observing = dict(obs=policy.obs, camera=policy.camera, image_size=policy.image_size[0],
                     n_obs_steps=policy.n_obs_steps, frame_stride=policy.frame_stride)
    by_hand = lookat.evaluate(wrapped, seeds, task=policy.task, space=policy.space, **observing)
    own = lookat.evaluate(policy, seeds)
    assert [(r["seed"], r["success"], r["steps"]) for r in by_hand["rollouts"]] == \
           [(r["seed"], r["success"], r["steps"]) for r in own["rollouts"]]
    # Asked in order, chunk by chunk: rollout_noise_seed(seed, 0), (seed, 1), ...
    first = [lookat.rollout_noise_seed(seeds[0], k) for k in range(3)]
    assert given[:3] == first and first == [seeds[0] * 1000003 + k for k in range(3)]


def test_predict_answers_chunks_for_one_and_for_many_environments():
    policy = lookat.Policy.load(SHIPPED / "pick_place_L_E")
    h, w = policy.image_size
    venv = lookat.make_vec_env("pick_place", 2, space=policy.space, obs=policy.obs, image_size=h)
    obs, _ = venv.reset(seed=3000000)
    history = [obs] * policy.n_obs_steps
    chunks = policy.predict(history, noise_seeds=[1, 2])
    assert chunks.shape == (2, policy.n_action_steps, 10)
    single = {"agent_pos": obs["agent_pos"][0], "pixels": {"ego": obs["pixels"]["ego"][0]}}
    one = policy.predict([single] * policy.n_obs_steps, noise_seeds=[1])
    assert one.shape == (policy.n_action_steps, 10)
    np.testing.assert_allclose(one, chunks[0], atol=1e-4)  # the same seed, the same noise
    with pytest.raises(ValueError, match="n_obs_steps"):
        policy.predict([single])
    with pytest.raises(KeyError, match="pixels"):
        policy.predict([{"agent_pos": single["agent_pos"]}] * policy.n_obs_steps)
    with pytest.raises(ValueError, match="'ego' must be a uint8 array"):
        policy.predict([{"agent_pos": single["agent_pos"], "pixels": {"ego": single["pixels"]["ego"] / 255.0}}] * 2)
    with pytest.raises(ValueError, match="finite"):
        policy.predict([{"agent_pos": single["agent_pos"] * np.nan, "pixels": single["pixels"]}] * 2)
    with pytest.raises(ValueError, match="'ego' must have shape"):
        policy.predict([{"agent_pos": single["agent_pos"], "pixels": {"ego": np.zeros((8, 8, 3), np.uint8)}}] * 2)


def test_any_callable_is_evaluated_in_the_tasks():
    calls = []

    def hold_still(history):
        calls.append(len(history))
        return np.array([history[-1]["agent_pos"]] * 4)

    result = lookat.evaluate(hold_still, [5, 6], task="microwave", space="L_E", obs="privileged", n_obs_steps=2,
                             frame_stride=2, workers=2)
    assert [r["seed"] for r in result["rollouts"]] == [5, 6]
    assert result["success_rate"] == 0.0 and all(r["steps"] > 0 for r in result["rollouts"])
    assert result["visible_fraction"] is None and set(calls) == {2}
    with pytest.raises(ValueError, match=r"shape \(k, 10\)"):
        lookat.evaluate(lambda history: np.zeros(3), [5], task="microwave", space="L_E", obs="privileged")
    with pytest.raises(ZeroDivisionError):
        lookat.evaluate(lambda history: 1 / 0, [5], task="microwave", space="L_E", obs="privileged")


def test_an_ablated_image_is_what_the_callable_is_shown():
    brightest = []

    def look(history):
        brightest.append(int(history[-1]["pixels"]["ego"].max()))
        return np.array([history[-1]["agent_pos"]] * 8)

    seen = dict(task="microwave", space="L_E", obs="image", image_size=16, frame_stride=5)
    lookat.evaluate(look, [5], **seen)
    assert max(brightest) > 0
    brightest.clear()
    result = lookat.evaluate(look, [5], image="black", **seen)
    assert result["image"] == "black" and brightest and max(brightest) == 0
    with pytest.raises(ValueError, match="needs the saved rollouts"):
        lookat.evaluate(look, [5], image="other-rollout", **seen)
    with pytest.raises(ValueError, match="--image must be seen, black or other-rollout"):
        lookat.evaluate(look, [5], image="noise", **seen)


def test_bad_policies_and_seeds_are_refused(tmp_path):
    with pytest.raises(FileNotFoundError, match="no run directory"):
        lookat.Policy.load(tmp_path / "nothing")
    damaged = tmp_path / "damaged"
    damaged.mkdir()
    for f in (SHIPPED / "pick_place_L_E").iterdir():
        (damaged / f.name).write_bytes(f.read_bytes())
    weights = bytearray((damaged / "weights.pt").read_bytes())
    weights[len(weights) // 2] ^= 0xFF
    (damaged / "weights.pt").write_bytes(bytes(weights))
    with pytest.raises(RuntimeError, match="weights"):
        lookat.Policy.load(damaged)
    policy = lookat.Policy.load(SHIPPED / "pick_place_L_E")
    with pytest.raises(ValueError, match="was used to collect the training data"):
        lookat.evaluate(policy, [policy.train_seeds[0]])
    with pytest.raises(ValueError, match="brings its own"):
        lookat.evaluate(policy, [3000000], space="C")
