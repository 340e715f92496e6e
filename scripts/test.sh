#!/usr/bin/env bash
# The README's second command (and CI's): install, build, run every test.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/scripts/install-deps.sh"
"$root/scripts/build.sh"
cd "${LOOKAT_BUILD_DIR:-$root/build}"
# Tests run two at a time and each uses one thread (see DESIGN.md).
ctest --output-on-failure -j "${LOOKAT_JOBS:-$(nproc)}"
