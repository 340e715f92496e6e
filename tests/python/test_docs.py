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


def test_the_readmes_python_snippet_runs_as_written(tmp_path):
    import os
    import re
    import subprocess
    import sys
    from pathlib import Path

    import pytest

    binary = os.environ.get("LOOKAT_BIN")
    if not binary:
        pytest.skip("LOOKAT_BIN is not set (ctest sets it)")
    root = Path(__file__).resolve().parents[2]
    section = (root / "README.md").read_text().split("## From Python", 1)[1]
    snippet = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    # What the snippet says it needs: the dataset its comment names, the committed results.
    made = re.search(r"`(lookat collect [^`]+)`", snippet).group(1).split()[1:]
    subprocess.run([binary, *made], cwd=tmp_path, check=True, capture_output=True, timeout=300)
    (tmp_path / "results").symlink_to(root / "results")
    package_dir = str(Path(lookat.__file__).resolve().parents[1])  # the lookat under test, from any folder
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([package_dir, os.environ.get("PYTHONPATH", "")]))
    out = subprocess.run([sys.executable, "-c", snippet], cwd=tmp_path, capture_output=True, text=True, timeout=600,
                         env=env)
    assert out.returncode == 0, out.stderr[-3000:]
    rate, *_ = out.stdout.split()
    assert 0.0 <= float(rate) <= 1.0
