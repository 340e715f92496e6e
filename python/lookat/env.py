"""lookat's tasks with the Gymnasium API: make_env(...) -> an environment whose
reset/step/render follow gymnasium.Env. The simulation, the IK and the
observations are the C++ library's (lookat.EnvCore); this file only adapts
their shapes. Spaces are gymnasium's Box and Dict when gymnasium is importable,
else Box and Dict below, with the same fields."""

import numpy as np

from ._lookat import EnvCore
from ._lookat import VectorEnvCore as lookat_core_vector

try:  # gymnasium is optional; Debian 12 does not package it
    from gymnasium import spaces as _gym_spaces
except ImportError:  # pragma: no cover - exercised where gymnasium is missing
    _gym_spaces = None


class Box:
    """A box of numbers, as gymnasium.spaces.Box: low, high, shape, dtype, sample(), contains()."""

    def __init__(self, low, high, shape, dtype, seed=None):
        self.low = np.broadcast_to(np.asarray(low, dtype=dtype), shape).copy()
        self.high = np.broadcast_to(np.asarray(high, dtype=dtype), shape).copy()
        self.shape, self.dtype = tuple(shape), np.dtype(dtype)
        self._rng = np.random.default_rng(seed)

    def seed(self, seed=None):
        self._rng = np.random.default_rng(seed)

    def sample(self):
        if np.issubdtype(self.dtype, np.integer):
            return self._rng.integers(self.low, self.high, endpoint=True, dtype=self.dtype)
        low = np.where(np.isfinite(self.low), self.low, -1.0)
        high = np.where(np.isfinite(self.high), self.high, 1.0)
        return self._rng.uniform(low, high).astype(self.dtype)

    def contains(self, x):
        x = np.asarray(x)
        return x.shape == self.shape and bool(np.all(x >= self.low) and np.all(x <= self.high))

    def __repr__(self):
        return f"Box({self.low.min()}, {self.high.max()}, {self.shape}, {self.dtype})"


class Dict(dict):
    """A dict of spaces, as gymnasium.spaces.Dict: .spaces, sample(), contains()."""

    @property
    def spaces(self):
        return self

    def sample(self):
        return {k: s.sample() for k, s in self.items()}

    def contains(self, x):
        return isinstance(x, dict) and x.keys() == self.keys() and all(s.contains(x[k]) for k, s in self.items())


def _box(low, high, shape, dtype):
    if _gym_spaces is not None:
        return _gym_spaces.Box(low=low, high=high, shape=shape, dtype=dtype)
    return Box(low, high, shape, dtype)


def _dict(entries):
    return _gym_spaces.Dict(entries) if _gym_spaces is not None else Dict(entries)


def _observation_space(core, lead):
    """The observation dict's spaces (lead: () for one environment, (num_envs,) for a vector)."""
    entries = {"agent_pos": _box(-np.inf, np.inf, lead + (core.agent_dim,), np.float64)}
    extra = core.state_dim - core.agent_dim
    if core.obs == "privileged":
        entries["environment_state"] = _box(-np.inf, np.inf, lead + (extra,), np.float64)
    if core.obs == "visible":
        entries["visible"] = _box(-np.inf, np.inf, lead + (extra,), np.float64)
    if core.obs == "image":
        size = core.image_size
        entries["pixels"] = _dict({core.camera: _box(0, 255, lead + (size, size, 3), np.uint8)})
    return _dict(entries)


class LookatEnv:
    """A lookat task (pick_place, microwave, occluded_pick) with the Gymnasium API.

    Actions are vectors of a state-action space (lookat.spaces), reached through its IK
    over frame_stride control steps at 50 Hz (one step() is one policy action, as lookat eval
    carries it out); an episode is truncated after max_steps control steps (0: the task's
    limit). Observations follow LeRobot's gym_aloha convention: {"agent_pos": the robot state
    in the space, "pixels": {camera: uint8 (H, W, 3)}} in image mode, "environment_state" in
    privileged mode, "visible" in visible mode. info: is_success, target_in_view,
    target_visible_fraction, steps, ik_converged, qpos. An action outside action_space is
    carried out as lookat eval carries it out: a C-space action is clamped to the joint limits,
    an IK space's target is reached as far as the joint limits allow, and info["ik_converged"]
    is False for that step.
    """

    metadata = {"render_modes": ["rgb_array"]}

    def __init__(self, task, space="L_E", obs="image", camera="ego", image_size=96, seed=None, frame_stride=1,
                 max_steps=0, robot=None, render_mode="rgb_array"):
        self.core = EnvCore(task, space=space, obs=obs, camera=camera, image_size=image_size,
                            frame_stride=frame_stride, max_steps=max_steps, robot=robot)
        self.task, self.render_mode = task, render_mode
        self.metadata = dict(self.metadata, render_fps=self.core.control_hz / frame_stride)
        self._seed = seed
        self._episode = 0
        low, high = self.core.action_bounds
        self.action_space = _box(low, high, (self.core.action_dim,), np.float64)
        self.observation_space = _observation_space(self.core, ())

    def reset(self, seed=None, options=None):
        """Starts an episode: of `seed` when given, else the next after the last seed (from make_env's seed, or 0)."""
        if seed is not None:
            self._seed, self._episode = seed, 0
        episode_seed = (self._seed or 0) + self._episode
        self._episode += 1
        obs, _, _, _, info = self.core.reset(int(episode_seed))
        info["seed"] = int(episode_seed)
        return obs, info

    def step(self, action):
        """One action of the space -> (obs, reward, terminated, truncated, info)."""
        return self.core.step(np.asarray(action, dtype=np.float64))

    def step_command(self, command):
        """One control step commanding a configuration (17,) directly, as lookat.Expert does."""
        return self.core.step_command(np.asarray(command, dtype=np.float64))

    def render(self):
        """The overview camera's picture, uint8 (256, 256, 3)."""
        return self.core.render("static:overview", 256, 256)

    def close(self):
        """Nothing to release early: the worlds go with the object."""

    @property
    def unwrapped(self):
        return self

    def __repr__(self):
        return f"LookatEnv({self.core!r})"


def make_env(task, space="L_E", obs="image", camera="ego", image_size=96, seed=None, **kwargs):
    """A lookat task as a Gymnasium environment; see LookatEnv."""
    return LookatEnv(task, space=space, obs=obs, camera=camera, image_size=image_size, seed=seed, **kwargs)


class LookatVectorEnv:
    """num_envs environments of one task stepped together on worker threads (lookat.VectorEnvCore).

    reset(seed=s) starts environment i at seed s + i; step(actions) takes an array of shape
    (num_envs, action_dim) and answers arrays with a leading axis of num_envs. An environment
    whose episode ended is reset at the next step (its action ignored) with its seed + num_envs,
    as Gymnasium's vector environments do ("next-step" autoreset).
    """

    def __init__(self, task, num_envs, space="L_E", obs="image", camera="ego", image_size=96, seed=None,
                 frame_stride=1, max_steps=0, threads=0, robot=None):
        self.core = lookat_core_vector(task, num_envs, space=space, obs=obs, camera=camera, image_size=image_size,
                                       frame_stride=frame_stride, max_steps=max_steps, threads=threads, robot=robot)
        self.num_envs, self._seed = num_envs, seed
        low, high = self.core.action_bounds
        self.single_action_space = _box(low, high, (self.core.action_dim,), np.float64)
        self.action_space = _box(np.tile(low, (num_envs, 1)), np.tile(high, (num_envs, 1)),
                                 (num_envs, self.core.action_dim), np.float64)
        self.observation_space = _observation_space(self.core, (num_envs,))

    def reset(self, seed=None, options=None):
        """Starts environment i at seed + i (seed: the last one given, else 0) -> (obs, info)."""
        if seed is not None:
            self._seed = seed
        base = int(self._seed or 0)
        obs, _, _, _, info = self.core.reset([base + i for i in range(self.num_envs)])
        info["seed"] = np.array(self.core.seeds)
        return obs, info

    def step(self, actions):
        """Actions (num_envs, action_dim) -> batched (obs, rewards, terminated, truncated, info)."""
        obs, rewards, terminated, truncated, info = self.core.step(np.asarray(actions, dtype=np.float64))
        info["seed"] = np.array(self.core.seeds)
        return obs, rewards, terminated, truncated, info

    def close(self):
        """Nothing to release early: the worlds go with the object."""


def make_vec_env(task, num_envs, space="L_E", obs="image", camera="ego", image_size=96, seed=None, **kwargs):
    """num_envs lookat environments stepped together; see LookatVectorEnv."""
    return LookatVectorEnv(task, num_envs, space=space, obs=obs, camera=camera, image_size=image_size, seed=seed,
                           **kwargs)
