#!/usr/bin/env bash
# The policy on an NVIDIA GPU: builds, against a CUDA libtorch, only what needs
# no simulator (the policy's networks and lookat-gpu-check; no MuJoCo, NLopt or
# HDF5), then checks one batch's loss and gradients on CUDA against the CPU's,
# trains a few steps on CUDA, runs the benchmark (paper preset, images) and
# prints the JSON. Needs cmake, a C++20 compiler, Eigen, yaml-cpp,
# nlohmann-json and CLI11 (Debian: scripts/install-deps.sh has them).
# Usage: LOOKAT_TORCH_DIR=/opt/libtorch/share/cmake/Torch scripts/gpu-check.sh [lookat-gpu-check options]
#   e.g. --preset paper --obs image --batch 64; --allow-cpu runs it without CUDA.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${LOOKAT_GPU_BUILD_DIR:-$root/build-gpu}"
torch_dir="${LOOKAT_TORCH_DIR:-${Torch_DIR:-}}"
[ -n "$torch_dir" ] || echo "gpu-check: LOOKAT_TORCH_DIR is not set; using the libtorch CMake finds (Debian's has no CUDA)" >&2
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DLOOKAT_POLICY_ONLY=ON -DLOOKAT_BUILD_TESTS=OFF \
  ${torch_dir:+-DTorch_DIR="$torch_dir"} >/dev/null
cmake --build "$build" -j "${LOOKAT_JOBS:-$(nproc)}" --target lookat-gpu-check
[ "$#" -gt 0 ] || set -- --preset paper --obs image
"$build/lookat-gpu-check" "$@"
