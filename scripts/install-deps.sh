#!/usr/bin/env bash
# Installs the Debian 12 packages lookat needs, then the PyPI packages of
# python/requirements.txt into a venv outside the clone (scripts/python-env.sh
# says where; a second clone reuses it). Idempotent: installs only what is
# missing. Works as root (no sudo needed) or as a user with sudo.
# LOOKAT_SKIP_PYPI=1 leaves the venv out (the core needs none of it).
set -euo pipefail

# One package per line; README.md says what each is for.
packages=(
  build-essential       # C++20 compiler
  cmake                 # build system
  libeigen3-dev         # linear algebra: rotations, FK, Jacobians
  libnlopt-dev          # SLSQP optimiser for the IK solvers
  liborocos-kdl-dev     # KDL, the reference IK beside ours in lookat bench ik
  libmujoco-dev         # physics; the tests check FK against MuJoCo's kinematics
  libqhull-dev          # needed by MuJoCo's CMake config at generate time
  nlohmann-json3-dev    # JSON lines in and out of the CLI, bench output
  libcli11-dev          # command-line parsing
  libhdf5-dev           # dataset files (HDF5, robomimic layout)
  libegl-dev            # headless OpenGL context (EGL surfaceless) for rendering
  libegl-mesa0          # Mesa's EGL driver
  libgl1-mesa-dri       # Mesa's software rasteriser (llvmpipe)
  libosmesa6-dev        # OSMesa, the fallback when EGL is unavailable
  libstb-dev            # PNG writing (stb_image_write)
  libplplot-dev         # PNG plots for the report: heatmaps, success curves (PLplot)
  plplot-driver-cairo   # PLplot's PNG output (pngcairo)
  libfftw3-dev          # the real FFT of the frequency analysis (FFTW)
  ffmpeg                # MP4 videos of demonstrations
  libtorch-dev          # the diffusion policy (libtorch, CPU)
  libgloo-dev           # headers of Gloo, libtorch's collectives for data-parallel training
  libopenblas0-openmp   # fast BLAS for libtorch (2-6x over the reference BLAS)
  libyaml-cpp-dev       # policy presets and settings (YAML)
  libgtest-dev          # unit tests
  clang                 # libFuzzer targets (scripts/fuzz.sh)
  libclang-rt-14-dev    # libFuzzer and the sanitizer runtimes for clang
  libblosc-dev          # Blosc, the compressor of zarr stores (lookat convert)
  libglfw3-dev          # the window of lookat teleop and lookat view (GLFW)
  libsdl2-dev           # gamepads for lookat teleop (SDL2's game-controller API)
  libspnav-dev          # SpaceMice for lookat teleop (libspnav, through spacenavd)
  xvfb                  # a virtual display, so the window's tests run without a screen
  xauth                 # xvfb-run's display authorisation
  xdotool               # a test presses keys in the teleoperation window (XTest)
  python3-h5py          # a test reads the datasets the way h5py users will
  python3-zarr          # a test reads lookat convert's zarr stores the way diffusion_policy users will
  python3-dev           # the Python module's headers (import lookat)
  python3-venv          # the venv of PyPI's packages (python/requirements.txt)
  pybind11-dev          # the Python module's bindings
  python3-numpy         # the Python module's arrays
  python3-pytest        # the Python module's tests
  python3-pytest-timeout  # a time limit on each of them
  python3-torch         # the Python example that trains a policy in PyTorch on lookat data
  chromium              # tests only: the study's web page is opened in a real (headless) browser
  python3-websocket     # tests only: the page test drives Chromium through the DevTools protocol
)

missing=()
for pkg in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$pkg")
  fi
done

install_pypi_venv() {
  [ "${LOOKAT_SKIP_PYPI:-0}" = 1 ] && { echo "install-deps: LOOKAT_SKIP_PYPI=1: no PyPI venv"; return 0; }
  local root venv python
  root="$(cd "$(dirname "$0")/.." && pwd)"
  venv="$("$root/scripts/python-env.sh")"
  if "$root/scripts/python-env.sh" --ready >/dev/null; then
    echo "install-deps: the PyPI venv $venv is complete"
    return 0
  fi
  # Any CPython 3.10+ with venv; Debian's by default (python3-venv above).
  python="${LOOKAT_PYTHON:-$(command -v python3)}"
  echo "install-deps: installing python/requirements.txt into $venv (PyPI's torch is some GB)"
  rm -rf "$venv"
  "$python" -m venv "$venv"
  if ! "$venv/bin/pip" install -q --disable-pip-version-check -r "$root/python/requirements.txt"; then
    rm -rf "$venv"
    echo "install-deps: PyPI could not be reached or refused a package: no venv; the core is installed," \
         "and the tests that need PyPI will say they were skipped" >&2
    return 0
  fi
  touch "$venv/.lookat-complete"
}

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages already installed"
  install_pypi_venv
  exit 0
fi

if [ "$(id -u)" -eq 0 ]; then
  as_root=()
elif command -v sudo >/dev/null 2>&1; then
  as_root=(sudo)
else
  echo "install-deps: missing packages (${missing[*]}) and not root, and sudo is not available;" \
       "run this script as root or install them by hand" >&2
  exit 1
fi

echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${as_root[@]}" apt-get update -qq
"${as_root[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
install_pypi_venv
