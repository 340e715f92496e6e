"""Thin Python faces of the C++ expert, datasets, policies and evaluation
(lookat.ExpertCore, DatasetCore, PolicyCore, evaluate_policy/evaluate_callable).
The policy's extension (libtorch) is imported only when a policy is loaded."""

import inspect
import os
import sys

import numpy as np

from . import _lookat, native_policy


class Expert:
    """lookat collect's scripted expert driving an environment (make_env's or an EnvCore).

        expert = lookat.Expert(env)
        obs, info = expert.reset(seed=7)        # resets env with the seed and plans its episode
        while not expert.finished:
            command = expert.act()              # configuration to command (17,), as collect records it
            obs, reward, terminated, truncated, info = env.step_command(command)

    info["qpos"] before each act() and the commands are collect's obs/qpos and actions for that seed.
    """

    def __init__(self, env, max_joint_speed=2.0, tail_s=0.1):
        self.env = env
        self.core = _lookat.ExpertCore(getattr(env, "core", env), max_joint_speed=max_joint_speed, tail_s=tail_s)

    def reset(self, seed):
        """Resets the environment with `seed` and plans its episode; returns reset's (obs, info)."""
        if hasattr(self.env, "core"):
            answer = self.env.reset(seed=seed)
        else:  # an EnvCore answers (obs, reward, terminated, truncated, info)
            obs, _, _, _, info = self.env.reset(int(seed))
            answer = (obs, info)
        self.core.begin(int(seed))
        return answer

    def act(self):
        """The configuration (17,) to command for the next control step (env.step_command)."""
        return self.core.act()

    @property
    def finished(self):
        return self.core.finished

    def __repr__(self):
        return f"Expert({self.env!r})"


class Dataset:
    """The episodes of a lookat dataset (lookat collect, teleop, eval --save-rollouts) as numpy arrays.

    len(ds), ds[i] (an episode dict: seed, success, qpos, actions, object, visible, images, chunks),
    ds.episode(i, images=False), and the file's task, camera, image_size, control_hz and labels.
    """

    def __init__(self, path):
        self.path = str(path)
        self.core = _lookat.DatasetCore(self.path)

    def __len__(self):
        return len(self.core)

    def __getitem__(self, i):
        """ds[i] (negative from the end), or ds[a:b:c]: a list of episodes."""
        if isinstance(i, slice):
            return [self.core.episode(k) for k in range(*i.indices(len(self)))]
        if isinstance(i, bool) or not isinstance(i, (int, np.integer)):
            raise TypeError(f"a dataset is indexed by an int or a slice, got {type(i).__name__}")
        if not -len(self) <= i < len(self):
            raise IndexError(f"episode {i} is outside the dataset's {len(self)} episodes")
        return self.core.episode(int(i) % len(self))

    def __iter__(self):
        return (self.core.episode(i) for i in range(len(self)))

    def episode(self, i, images=True):
        """Episode i as a dict of arrays; images=False skips decoding the images (faster)."""
        return self.core.episode(i, images=images)

    def __getattr__(self, name):  # task, camera, image_size, control_hz, object_labels, env_args, ...
        if name == "core":
            raise AttributeError(name)
        return getattr(self.core, name)

    def __repr__(self):
        return f"Dataset({self.path!r}, task={self.core.task!r}, episodes={len(self)})"


class Policy:
    """A trained lookat policy: Policy.load(run_dir or exported folder).predict(history)."""

    def __init__(self, core):
        self.core = core

    @classmethod
    def load(cls, path, checkpoint="latest"):
        """A run directory of lookat train (its EMA weights at `checkpoint`) or a policy of lookat export."""
        exported_weights = os.path.join(str(path), "weights.pt")
        if os.path.isfile(os.path.join(str(path), "policy.json")) and not os.path.isfile(exported_weights):
            raise FileNotFoundError(f"{exported_weights}: the exported policy has no weights; export it again "
                                    "(lookat export RUN --out DIR)")
        return cls(native_policy.extension().PolicyCore(str(path), checkpoint=str(checkpoint)))

    def predict(self, history, noise_seeds=None):
        """history: the last n_obs_steps observations, oldest first -> (n_action_steps, dim) actions
        (or (N, n_action_steps, dim) for a vector environment's observations)."""
        return self.core.predict(list(history), None if noise_seeds is None else [int(s) for s in noise_seeds])

    def __getattr__(self, name):  # task, space, obs, camera, n_obs_steps, n_action_steps, frame_stride, ...
        if name == "core":
            raise AttributeError(name)
        return getattr(self.core, name)

    def __repr__(self):
        return repr(self.core).replace("lookat.PolicyCore", "lookat.Policy")


def evaluate(policy, seeds, task=None, space=None, workers=1, viewpoint="follow", image="seen", donor="", robot=None,
             **observing):
    """Closed-loop rollouts on `seeds`, reporting what lookat eval reports (success_rate, success_ci95,
    duration_mean_steps, visible_fraction, ...) and `rollouts`: seed, success, steps, ik_failures, target_in_view.

    policy: a loaded Policy (the code path of lookat eval: the same outcome and steps per seed), or any
    callable history -> actions (k, dim) in `space`, given task, space and how it observes
    (obs="image", camera="ego", image_size=96, n_obs_steps=2, frame_stride=1). A callable with a
    `noise_seed` parameter is also given the seed lookat eval would give a policy's noise for that request
    (lookat.rollout_noise_seed(seed, chunk)), so a stochastic policy can draw the same noise.
    viewpoint ("follow", "hold-after:T", "expert"), image ("seen", "black", "other-rollout") and donor (an
    evaluation saved with --save-rollouts) are the ablations of lookat eval --viewpoint, --image, --donor."""
    seeds = [int(s) for s in seeds]
    core = policy.core if isinstance(policy, Policy) else policy
    policy_extension = sys.modules.get("lookat._lookat_policy")  # a PolicyCore exists only once it is loaded
    if policy_extension is not None and isinstance(core, policy_extension.PolicyCore):
        if observing or (task not in (None, core.task)) or (space not in (None, core.space)):
            raise ValueError("a loaded policy brings its own task, space and observation settings")
        return policy_extension.evaluate_policy(core, seeds, workers=workers, viewpoint=viewpoint, image=image, donor=str(donor),
                                       robot=robot)
    if not callable(policy) or task is None or space is None:
        raise ValueError("policy must be a lookat.Policy, or a callable with task= and space= given")
    return _lookat.evaluate_callable(policy, task, space, seeds, workers=workers, viewpoint=viewpoint, image=image,
                                     donor=str(donor), robot=robot, pass_noise_seed=_takes_noise_seed(policy),
                                     **observing)


def _takes_noise_seed(policy):
    try:
        return "noise_seed" in inspect.signature(policy).parameters
    except (TypeError, ValueError):  # a builtin without a signature
        return False
