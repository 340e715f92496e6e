"""lookat's tasks with the Gymnasium API: make_env(...) -> an environment whose
reset/step/render follow gymnasium.Env. The simulation, the IK and the
observations are the C++ library's (lookat.EnvCore); this file only adapts
their shapes. Where gymnasium is importable the environments are gymnasium.Env
and gymnasium.vector.VectorEnv with gymnasium's Box and Dict; else the Box and
Dict below stand in, with the same fields."""

import threading

import numpy as np

from ._lookat import MAX_SEED, EnvCore
from ._lookat import VectorEnvCore as lookat_core_vector

try:  # gymnasium is optional; Debian 12 does not package it
    import gymnasium as _gym
    from gymnasium import spaces as _gym_spaces
except ImportError:  # pragma: no cover - exercised where gymnasium is missing
    _gym, _gym_spaces = None, None

# A reset without a seed (and none given to make_env) draws its first seed from
# [2**40, MAX_SEED]: above every range lookat's studies use (training from 0,
# test and validation seeds in the millions), within what a seed may be.
UNSEEDED_LOW, SEED_LIMIT = 2**40, MAX_SEED + 1
RENDER_MODES = ["rgb_array"]


class EnvClosedError(RuntimeError):
    """The environment was used after close()."""


class ConcurrentUseError(RuntimeError):
    """A second thread called the environment while a first was inside it; give each thread its own."""


def checked_seed(seed):
    """An int seed within [0, 2**53) (what lookat eval accepts), else TypeError/ValueError naming the limit."""
    if isinstance(seed, (bool, float)) or not isinstance(seed, (int, np.integer)):
        raise TypeError(f"a seed must be an int, got {seed!r} ({type(seed).__name__})")
    if not 0 <= int(seed) < SEED_LIMIT:
        raise ValueError(f"a seed must lie in [0, 2**53 - 1], got {seed}")
    return int(seed)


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

    __contains__ = contains  # `obs in space`, as gymnasium's spaces allow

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

    def __contains__(self, x):  # `obs in space`; a dict's own `in` would test for a key
        return self.contains(x)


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


class _Guard:
    """One caller at a time inside an environment: a second thread raises ConcurrentUseError, never a crash."""

    def __init__(self, name):
        self._lock, self._name = threading.Lock(), name
        self.closed = False

    def __enter__(self):
        if self.closed:
            raise EnvClosedError(f"{self._name} was closed; make a new one")
        if not self._lock.acquire(blocking=False):
            raise ConcurrentUseError(f"{self._name} is in use by another thread; give each thread its own environment")
        return self

    def __exit__(self, *exc):
        self._lock.release()


_EnvBase = _gym.Env if _gym is not None else object


class LookatEnv(_EnvBase):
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
    is False for that step. render() answers the overview camera (render_mode "rgb_array").
    One thread at a time: a second one raises ConcurrentUseError.
    """

    metadata = {"render_modes": RENDER_MODES}

    def __init__(self, task, space="L_E", obs="image", camera="ego", image_size=96, seed=None, frame_stride=1,
                 max_steps=0, robot=None, render_mode="rgb_array"):
        if render_mode not in RENDER_MODES + [None]:
            raise ValueError(f"render_mode {render_mode!r} is not supported; the modes: {RENDER_MODES} (or None)")
        self.core = EnvCore(task, space=space, obs=obs, camera=camera, image_size=image_size,
                            frame_stride=frame_stride, max_steps=max_steps, robot=robot)
        self.task, self.render_mode = task, render_mode
        # One step() is one policy action: frame_stride control steps at control_hz.
        self.metadata = dict(self.metadata, render_fps=self.core.control_hz / frame_stride)
        self._seed = None if seed is None else checked_seed(seed)
        self._episode = 0
        self._guard = _Guard(f"the {task} environment")
        low, high = self.core.action_bounds
        self.action_space = _box(low, high, (self.core.action_dim,), np.float64)
        self.observation_space = _observation_space(self.core, ())

    def reset(self, seed=None, options=None):
        """Starts an episode: of `seed` when given, else the next after the last seed (make_env's seed, or
        one drawn from [2**40, 2**53), outside the ranges of lookat's training, validation and test seeds)."""
        if seed is not None:
            self._seed, self._episode = checked_seed(seed), 0
        if _gym is not None:
            super().reset(seed=seed)  # gymnasium's np_random, seeded as it expects
        if self._seed is None:
            rng = self.np_random if _gym is not None else np.random.default_rng()
            self._seed = int(rng.integers(UNSEEDED_LOW, SEED_LIMIT))
        episode_seed = self._seed + self._episode
        self._episode += 1
        with self._guard:
            obs, _, _, _, info = self.core.reset(episode_seed)
        info["seed"] = episode_seed
        return obs, info

    def step(self, action):
        """One action of the space -> (obs, reward, terminated, truncated, info)."""
        with self._guard:
            return self.core.step(np.asarray(action, dtype=np.float64))

    def step_command(self, command):
        """One control step commanding a configuration (17,) directly, as lookat.Expert does."""
        with self._guard:
            return self.core.step_command(np.asarray(command, dtype=np.float64))

    def render(self):
        """The overview camera's picture, uint8 (256, 256, 3); None with render_mode None."""
        if self.render_mode is None:
            return None
        with self._guard:
            return self.core.render("static:overview", 256, 256)

    def close(self):
        """Marks the environment closed: a later call raises EnvClosedError (the worlds go with the object)."""
        self._guard.closed = True

    @property
    def unwrapped(self):
        return self

    def __repr__(self):
        return f"LookatEnv({self.core!r})"


def make_env(task, space="L_E", obs="image", camera="ego", image_size=96, seed=None, **kwargs):
    """A lookat task as a Gymnasium environment; see LookatEnv."""
    return LookatEnv(task, space=space, obs=obs, camera=camera, image_size=image_size, seed=seed, **kwargs)


_VectorEnvBase = _gym.vector.VectorEnv if _gym is not None else object


class LookatVectorEnv(_VectorEnvBase):
    """num_envs environments of one task stepped together on worker threads (lookat.VectorEnvCore).

    reset(seed=s) starts environment i at seed s + i (or at seeds[i] for a list); step(actions) takes an
    array of shape (num_envs, action_dim) and answers arrays with a leading axis of num_envs. An
    environment whose episode ended is reset at the next step (its action ignored) with its seed +
    num_envs, as Gymnasium's vector environments do ("next-step" autoreset, metadata["autoreset_mode"]).
    """

    metadata = {"render_modes": [], "autoreset_mode": "next_step"}

    def __init__(self, task, num_envs, space="L_E", obs="image", camera="ego", image_size=96, seed=None,
                 frame_stride=1, max_steps=0, threads=0, robot=None, render_mode=None):
        if render_mode is not None:
            raise ValueError(f"a vector environment renders nothing: render_mode must be None, got {render_mode!r}")
        self.core = lookat_core_vector(task, num_envs, space=space, obs=obs, camera=camera, image_size=image_size,
                                       frame_stride=frame_stride, max_steps=max_steps, threads=threads, robot=robot)
        self.num_envs, self.render_mode = num_envs, None
        self._seed = None if seed is None else checked_seed(seed)
        self._guard = _Guard(f"the {task} vector environment")
        if _gym is not None:
            self.metadata = dict(self.metadata, autoreset_mode=_gym.vector.AutoresetMode.NEXT_STEP)
        self.metadata = dict(self.metadata, render_fps=self.core.control_hz / frame_stride)
        low, high = self.core.action_bounds
        self.single_action_space = _box(low, high, (self.core.action_dim,), np.float64)
        self.action_space = _box(np.tile(low, (num_envs, 1)), np.tile(high, (num_envs, 1)),
                                 (num_envs, self.core.action_dim), np.float64)
        self.single_observation_space = _observation_space(self.core, ())
        self.observation_space = _observation_space(self.core, (num_envs,))

    def reset(self, seed=None, options=None):
        """Starts environment i at seed + i, or at seed[i] for a list of num_envs seeds (seed: the last one
        given, else one drawn as LookatEnv.reset draws it) -> (obs, info)."""
        if isinstance(seed, (list, tuple, np.ndarray)):
            seeds = [checked_seed(s) for s in seed]
            if len(seeds) != self.num_envs:
                raise ValueError(f"reset(seed=[...]) needs {self.num_envs} seeds, got {len(seeds)}")
            self._seed = seeds[0]
        else:
            if seed is not None:
                self._seed = checked_seed(seed)
            if self._seed is None:
                self._seed = int(np.random.default_rng().integers(UNSEEDED_LOW, SEED_LIMIT - self.num_envs))
            seeds = [self._seed + i for i in range(self.num_envs)]
        with self._guard:
            obs, _, _, _, info = self.core.reset(seeds)
            info["seed"] = np.array(self.core.seeds)
        return obs, info

    def step(self, actions):
        """Actions (num_envs, action_dim) -> batched (obs, rewards, terminated, truncated, info)."""
        with self._guard:
            obs, rewards, terminated, truncated, info = self.core.step(np.asarray(actions, dtype=np.float64))
            info["seed"] = np.array(self.core.seeds)
        return obs, rewards, terminated, truncated, info

    def close(self, **kwargs):
        """Marks the environments closed: a later call raises EnvClosedError."""
        self._guard.closed = True
        self.closed = True


def make_vec_env(task, num_envs, space="L_E", obs="image", camera="ego", image_size=96, seed=None, **kwargs):
    """num_envs lookat environments stepped together; see LookatVectorEnv."""
    return LookatVectorEnv(task, num_envs, space=space, obs=obs, camera=camera, image_size=image_size, seed=seed,
                           **kwargs)
