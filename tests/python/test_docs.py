"""Every public class and function of lookat says what it does (beyond pybind11's signature line)."""
import inspect

import lookat


def described(obj):
    doc = inspect.getdoc(obj) or ""
    lines = [line for line in doc.splitlines() if line.strip()]
    # pybind11 puts the signature first ("name(arg: type) -> type"); a description must follow it.
    text = [line for line in lines if not (line.startswith(getattr(obj, "__name__", "?") + "(") and "->" in line)]
    return bool(text)


def public(namespace):
    return [(name, getattr(namespace, name)) for name in dir(namespace) if not name.startswith("_")]


def test_every_class_and_function_has_a_docstring():
    missing = []
    for module in (lookat, lookat.ik, lookat.spaces, lookat.gym):
        for name, obj in public(module):
            if inspect.ismodule(obj) or not callable(obj):
                continue
            if not described(obj):
                missing.append(f"{module.__name__}.{name}")
            if inspect.isclass(obj):
                for method_name, method in public(obj):
                    if callable(method) and not isinstance(method, type) and not described(method):
                        missing.append(f"{module.__name__}.{name}.{method_name}")
    assert not missing, "no docstring: " + ", ".join(sorted(set(missing)))


def test_reprs_name_what_they_hold():
    env = lookat.make_env("microwave", space="C", obs="privileged")
    assert "microwave" in repr(env) and "'C'" in repr(env)
    assert "Robot" in repr(lookat.Robot())


def test_vector_env_is_make_vec_envs_class():
    venv = lookat.VectorEnv("microwave", 2, obs="privileged", threads=1)
    obs, info = venv.reset(seed=1)
    assert isinstance(venv, lookat.LookatVectorEnv) and obs["agent_pos"].shape == (2, 10)
    assert list(info["seed"]) == [1, 2]
