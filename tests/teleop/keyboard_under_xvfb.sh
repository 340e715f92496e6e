#!/bin/sh
# The keyboard device end to end: X key events (XTest, as a person's) drive
# lookat teleop's window on a virtual display. W held for 1.5 s moves the
# gripper along +x; Enter saves the episode; Escape quits.
# Usage: keyboard_under_xvfb.sh LOOKAT_BIN   (run under xvfb-run -a)
set -eu
lookat=$1
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$lookat" teleop --task pick_place --out "$out/keys.h5" --device keyboard &
pid=$!
# The window exists before it is mapped, and an unmapped window cannot take
# the focus: wait until it is visible, then focus it (a few tries).
window=$(timeout 60 xdotool search --sync --onlyvisible --name "lookat teleop" | head -1)
for i in 1 2 3 4 5; do xdotool windowfocus --sync "$window" 2>/dev/null && break; sleep 0.5; done
sleep 0.5
xdotool keydown w; sleep 1.5; xdotool keyup w
sleep 0.3
xdotool key Return
sleep 0.5
xdotool key Escape
wait "$pid"
/usr/bin/python3 - "$lookat" "$out/keys.h5" <<'PY'
import json, subprocess, sys
import h5py
demo = h5py.File(sys.argv[2])["data/demo_0"]
assert demo.attrs["source"] == "teleop", demo.attrs["source"]
q = demo["obs/qpos"][:]
lines = "".join(json.dumps({"q": list(map(float, row))}) + "\n" for row in (q[0], q[-1]))
fk = [json.loads(l) for l in subprocess.run([sys.argv[1], "fk"], input=lines, capture_output=True, text=True,
                                            check=True).stdout.splitlines()]
dx, dy, dz = (b - a for a, b in zip(fk[0]["p_m"], fk[1]["p_m"]))
print(f"{len(q)} steps; the gripper moved dx={dx:.3f} dy={dy:.3f} dz={dz:.3f} m")
assert dx > 0.01 and abs(dy) < 0.01 and abs(dz) < 0.01, "W did not move the gripper along +x alone"
print("the keyboard drove the gripper along +x")
PY
