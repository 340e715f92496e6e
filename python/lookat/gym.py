"""Gymnasium registration: one id per task and space, lookat/<Task>-<space>-v0
(e.g. lookat/PickPlace-L_E-v0), the task's name in CamelCase, for the tasks the
core holds (lookat._lookat.task_names()). `import lookat` registers them where
gymnasium is importable, so that gymnasium.make and gymnasium.make_vec (its
"vector_entry_point", lookat's threaded vector env) work; gymnasium is optional
(Debian 12 does not package it). Keyword arguments of make reach make_env."""

from . import _lookat


def camel_case(task):
    """pick_place -> PickPlace."""
    return "".join(part.capitalize() for part in task.split("_"))


def env_id(task, space):
    """The registered id of a task and space, e.g. lookat/PickPlace-L_E-v0."""
    if task not in _lookat.task_names():
        raise ValueError(f"unknown task {task!r}; the tasks: {', '.join(_lookat.task_names())}")
    return f"lookat/{camel_case(task)}-{space}-v0"


def register(gymnasium=None):
    """Registers every task x space with gymnasium (or the module given); returns the ids."""
    if gymnasium is None:
        import gymnasium  # noqa: F811 - the real one when none is given
    ids = []
    for task in _lookat.task_names():
        for space in _lookat.spaces.names():
            id_ = env_id(task, space)
            if id_ not in gymnasium.registry:
                gymnasium.register(id=id_, entry_point="lookat.env:make_env",
                                   vector_entry_point="lookat.env:make_vec_env",
                                   kwargs={"task": task, "space": space})
            ids.append(id_)
    return ids
