#!/usr/bin/env bash
# The README's first command: install what is missing, build, run the main job.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/scripts/install-deps.sh"
"$root/scripts/build.sh"
lookat="${LOOKAT_BUILD_DIR:-$root/build}/lookat"
"$lookat" spaces
echo
"$lookat" bench ik
