"""lookat.gym.register against a stand-in gymnasium (Debian's Python has none; tests/pypi checks the real
one), and Debian's torch imported before or after lookat and its policy."""
import os
import subprocess
import sys
import types

import pytest

import lookat


def test_register_names_every_task_and_space_with_make_env():
    calls = []
    standin = types.SimpleNamespace(register=lambda **kwargs: calls.append(kwargs), registry={})
    ids = lookat.gym.register(standin)
    assert len(ids) == len(calls) == len(lookat._lookat.task_names()) * len(lookat.spaces.names())
    assert lookat._lookat.task_names() == ["pick_place", "microwave", "occluded_pick"]
    assert "lookat/PickPlace-L_E-v0" in ids and "lookat/OccludedPick-C-v0" in ids
    entry = calls[ids.index("lookat/Microwave-L_AA-v0")]
    assert entry["kwargs"] == {"task": "microwave", "space": "L_AA"}
    assert entry["vector_entry_point"] == "lookat.env:make_vec_env"
    module, name = entry["entry_point"].split(":")
    maker = getattr(__import__(module, fromlist=[name]), name)
    env = maker(**entry["kwargs"], obs="privileged")
    assert env.core.task == "microwave" and env.core.space == "L_AA"


@pytest.mark.parametrize("order", ["import torch, lookat", "import lookat, torch"])
def test_torch_and_lookat_import_together(order):
    pytest.importorskip("torch")
    # Debian's torch and lookat's C++ policy load the same libtorch, so the policy may sit beside it.
    code = (f"{order}; import numpy as np; t = torch.ones(3) * 2; lookat.PolicyCore; "
            "print(float(t.sum()), lookat.Robot().home.shape)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, env=os.environ)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split()[0] == "6.0"
