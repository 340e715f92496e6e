"""Gymnasium registration: lookat.gym.register() registers an id per task and space,
lookat/<Task>-<space>-v0 (e.g. lookat/PickPlace-L_E-v0), made by lookat.make_env.
gymnasium is optional (Debian 12 does not package it); register() needs it."""

from . import _lookat

TASKS = {"pick_place": "PickPlace", "microwave": "Microwave", "occluded_pick": "OccludedPick"}


def env_id(task, space):
    """The registered id of a task and space, e.g. lookat/PickPlace-L_E-v0."""
    return f"lookat/{TASKS[task]}-{space}-v0"


def register(gymnasium=None):
    """Registers every task x space with gymnasium (or the module given); returns the ids."""
    if gymnasium is None:
        import gymnasium  # noqa: F811 - the real one when none is given
    ids = []
    for task in TASKS:
        for space in _lookat.spaces.names():
            gymnasium.register(id=env_id(task, space), entry_point="lookat.env:make_env",
                               kwargs={"task": task, "space": space})
            ids.append(env_id(task, space))
    return ids
