"""Each extension links only what it binds, read from the dynamic loader itself
(ldd): the core (robot, IK, spaces, env, expert, datasets, evaluate with a
callable) links no libtorch, so that it loads beside a user's own torch; neither
links the report's plotting (PLplot) nor the frequency analysis's FFT (FFTW)."""
import shutil
import subprocess
import sys

import pytest

import lookat


def linked_libraries(path):
    if shutil.which("ldd") is None:
        pytest.skip("ldd is not on this machine")
    out = subprocess.run(["ldd", path], capture_output=True, text=True, check=True).stdout
    return [line.split()[0] for line in out.splitlines() if line.strip()]


def test_the_core_links_no_libtorch_no_plotting_and_no_fft():
    libraries = linked_libraries(lookat._lookat.__file__)
    assert any("libmujoco" in name for name in libraries), libraries  # the check reads real output
    unwanted = [name for name in libraries if name.startswith(("libtorch", "libc10", "libplplot", "libfftw"))]
    assert unwanted == [], f"the core extension links {unwanted}"


def test_the_policy_extension_links_libtorch_but_no_plotting():
    from lookat import _lookat_policy

    libraries = linked_libraries(_lookat_policy.__file__)
    assert any(name.startswith("libtorch_cpu") for name in libraries), libraries
    assert [name for name in libraries if name.startswith(("libplplot", "libfftw"))] == []


def test_import_lookat_maps_no_libtorch():
    # In a fresh interpreter: this one's other tests may have loaded the policy.
    code = ("import lookat; env = lookat.make_env('pick_place', space='L_E', obs='image'); env.reset(seed=3); "
            "print(sorted({l.split()[-1] for l in open('/proc/self/maps') if 'libtorch' in l or 'libc10' in l}))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=True)
    assert out.stdout.strip() == "[]", out.stdout
