"""`import lookat` beside PyPI's torch: either order works, the core maps no
libtorch of its own, and lookat's C++ policy (Debian's libtorch 1.13) refuses
with TorchConflictError rather than crash the process."""
import os

import pytest

from conftest import run_python

SHIPPED = os.path.join(os.environ.get("LOOKAT_SOURCE_DIR", ""), "results", "cpu", "policies", "microwave_L_AA")


@pytest.mark.parametrize("order", ["import torch, lookat", "import lookat, torch"])
def test_torch_and_lookat_import_in_either_order(order):
    out = run_python(f"{order}; t = torch.ones(3) * 2; print(float(t.sum()), lookat.Robot().home.shape, torch.__version__)")
    assert out.split()[0] == "6.0"
    assert not out.split()[-1].startswith("1.13")  # PyPI's torch, not Debian's


def test_after_stepping_an_image_env_the_process_maps_only_the_venvs_libtorch():
    out = run_python(
        "import sys, torch, lookat\n"
        "env = lookat.make_env('pick_place', space='L_E', obs='image')\n"
        "obs, _ = env.reset(seed=5)\n"
        "obs, *_ = env.step(obs['agent_pos'])\n"
        "assert obs['pixels']['ego'].std() > 0\n"
        "names = {l.split()[-1] for l in open('/proc/self/maps') if len(l.split()) >= 6}\n"
        "print('\\n'.join(sorted(n for n in names if 'torch' in n or 'libc10' in n)))\n")
    mapped = out.split()
    assert any("libtorch_cpu" in path for path in mapped), mapped  # torch itself is there
    torch_dir = run_python("import os, torch; print(os.path.dirname(torch.__file__))").strip()
    foreign = [path for path in mapped if not path.startswith(torch_dir)]
    assert foreign == [], f"beside PyPI's torch the process maps {foreign}"


def test_the_cpp_policy_beside_pypi_torch_raises_torch_conflict_error_both_ways():
    if not os.path.isdir(SHIPPED):
        pytest.skip(f"no shipped policy at {SHIPPED}")
    out = run_python(
        "import torch, lookat\n"
        "try:\n"
        f"    lookat.Policy.load({SHIPPED!r})\n"
        "except lookat.TorchConflictError as e:\n"
        "    print('refused:', e)\n")
    assert out.startswith("refused:") and "another libtorch" in out
    out = run_python(
        "import lookat\n"
        f"policy = lookat.Policy.load({SHIPPED!r})\n"
        "try:\n"
        "    import torch\n"
        "except lookat.TorchConflictError as e:\n"
        "    print('refused:', e)\n"
        "print(lookat.evaluate(policy, seeds=[4000000])['episodes'])\n")
    assert out.startswith("refused:") and "Debian's libtorch" in out
    assert out.split()[-1] == "1"  # and the policy still works
