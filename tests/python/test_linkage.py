"""The extension links only what it binds: the simulator, the IK, the datasets
and the policy, not the report's plotting (PLplot) nor the frequency
analysis's FFT (FFTW). Read from the dynamic loader itself (ldd)."""
import shutil
import subprocess

import pytest

import lookat


def linked_libraries(path):
    if shutil.which("ldd") is None:
        pytest.skip("ldd is not on this machine")
    out = subprocess.run(["ldd", path], capture_output=True, text=True, check=True).stdout
    return [line.split()[0] for line in out.splitlines() if line.strip()]


def test_the_extension_links_no_plotting_and_no_fft():
    libraries = linked_libraries(lookat._lookat.__file__)
    assert any("libmujoco" in name for name in libraries), libraries  # the check reads real output
    unwanted = [name for name in libraries if name.startswith(("libplplot", "libfftw"))]
    assert unwanted == [], f"the Python module links {unwanted}: it binds nothing of analysis/"
