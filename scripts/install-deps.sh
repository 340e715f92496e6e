#!/usr/bin/env bash
# Installs the Debian 12 packages lookat needs. Idempotent: installs only what
# is missing. Works as root (no sudo needed) or as a user with sudo.
set -euo pipefail

# One package per line; README.md says what each is for.
packages=(
  build-essential       # C++20 compiler
  cmake                 # build system
  libeigen3-dev         # linear algebra: rotations, FK, Jacobians
  libnlopt-dev          # SLSQP optimiser for the IK solvers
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

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages already installed"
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
