#!/usr/bin/env bash
# The README's first command: install what is missing, build, and run the main
# job, `lookat demo`: a small study of both tasks in the L_E, E_E and C spaces
# (about 15 minutes on 2 cores), written to lookat-demo/ in the working
# directory. Run it again to reuse what is finished; LOOKAT_DEMO_DIR changes
# the folder.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/scripts/install-deps.sh"
"$root/scripts/build.sh"
lookat="${LOOKAT_BUILD_DIR:-$root/build}/lookat"
"$lookat" demo --out "${LOOKAT_DEMO_DIR:-lookat-demo}"
