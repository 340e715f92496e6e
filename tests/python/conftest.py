"""Shared fixtures of the Python module's tests: the module as built, the robot,
and configurations the IK can reach."""
import os
import subprocess

import numpy as np
import pytest

import lookat


@pytest.fixture
def robot():
    return lookat.Robot()


@pytest.fixture
def reachable(robot):
    """Configurations near the home pose, within the limits: their FK poses are reachable targets."""
    rng = np.random.default_rng(7)
    qs = []
    for _ in range(6):
        q = robot.home + rng.uniform(-0.25, 0.25, size=lookat.CONFIG_DIM)
        q[[0, 8]] = rng.uniform(-0.1, 0.1, size=2)  # the rails
        qs.append(robot.clamp(q))
    return qs


def lookat_cli(command, lines):
    """Runs `lookat <command>` (the binary beside the module) on JSON lines."""
    binary = os.environ.get("LOOKAT_BIN")
    if not binary:
        pytest.skip("LOOKAT_BIN is not set (ctest sets it)")
    out = subprocess.run([binary, command], input="\n".join(lines) + "\n", capture_output=True, text=True,
                         timeout=60, check=True)
    return out.stdout.splitlines()
