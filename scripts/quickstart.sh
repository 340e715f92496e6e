#!/usr/bin/env bash
# The README's first command: install what is missing, build, run the main job.
# Until `lookat demo` exists, the main job is what works end to end today: the
# spaces, the IK benchmark, and a small pick-and-place dataset with a video,
# all written to lookat-quickstart/ in the working directory.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/scripts/install-deps.sh"
"$root/scripts/build.sh"
lookat="${LOOKAT_BUILD_DIR:-$root/build}/lookat"
out="${LOOKAT_QUICKSTART_DIR:-lookat-quickstart}"
mkdir -p "$out"
"$lookat" spaces
echo
"$lookat" bench ik
echo
"$lookat" collect --task pick_place --episodes 10 --seed 0 --workers 2 --out "$out/pick_place.h5" --force
"$lookat" inspect "$out/pick_place.h5" --space L_E
"$lookat" video "$out/pick_place.h5" --demo 0 --out "$out/pick_place_demo0.mp4" --force
echo
echo "Watch $out/pick_place_demo0.mp4: the expert picks and places the cube while the camera follows."
