#!/usr/bin/env bash
# Configures and builds lookat (Release) into build/ (or $LOOKAT_BUILD_DIR).
# LOOKAT_TORCH_DIR (or Torch_DIR) names another libtorch's CMake folder, e.g. a
# CUDA build's .../libtorch/share/cmake/Torch; Debian's CPU libtorch otherwise.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${LOOKAT_BUILD_DIR:-$root/build}"
jobs="${LOOKAT_JOBS:-$(nproc)}"
torch_dir="${LOOKAT_TORCH_DIR:-${Torch_DIR:-}}"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE="${CMAKE_BUILD_TYPE:-Release}" ${torch_dir:+-DTorch_DIR="$torch_dir"} \
  "$@" >/dev/null
cmake --build "$build" -j "$jobs"
