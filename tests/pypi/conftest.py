"""The tests of lookat on PyPI's stack (torch, gymnasium, mujoco), run by
tests/pypi/run.sh inside a venv where `pip install .` put lookat."""
import os
import subprocess
import sys

import pytest


def run_python(code, timeout=180):
    """Runs code in a fresh interpreter of this venv; returns its stdout (fails with its stderr)."""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=timeout,
                         env=dict(os.environ))
    assert out.returncode == 0, out.stderr[-3000:]
    return out.stdout


@pytest.fixture(scope="session", autouse=True)
def installed_by_pip():
    import lookat

    assert lookat.__file__.startswith(sys.prefix), f"lookat comes from {lookat.__file__}, not this venv's pip install"
