#!/usr/bin/env bash
# Configures and builds lookat (Release) into build/ (or $LOOKAT_BUILD_DIR).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${LOOKAT_BUILD_DIR:-$root/build}"
jobs="${LOOKAT_JOBS:-$(nproc)}"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE="${CMAKE_BUILD_TYPE:-Release}" >/dev/null
cmake --build "$build" -j "$jobs"
