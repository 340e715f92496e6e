"""Ctrl-C reaches lookat.evaluate and solve_batch within a second, while their
C++ works on other threads with the GIL released, as a KeyboardInterrupt."""
import os
import signal
import subprocess
import sys
import time

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SHIPPED = os.path.join(ROOT, "results", "cpu", "policies", "microwave_L_AA")

WORK = {
    "evaluate": f"policy = lookat.Policy.load({SHIPPED!r})\n"
                "lookat.evaluate(policy, seeds=range(4000000, 4000200), workers=2)\n",
    "evaluate_callable": "lookat.evaluate(lambda h: h[-1]['agent_pos'][None], seeds=range(4000000, 4000200),\n"
                         "                task='microwave', space='L_E', obs='privileged', workers=2)\n",
    "solve_batch": "robot = lookat.Robot()\n"
                   "T = robot.fk(robot.home)['T_world_tcp']\n"
                   "n = 400000\n"
                   "lookat.ik.EESolver(robot).solve_batch(np.tile(T[:3, 3], (n, 1)) + 0.3, T[:3, :3],\n"
                   "    robot.fk(robot.home)['T_world_cam'][:3, 3], robot.fk(robot.home)['T_world_cam'][:3, :3],\n"
                   "    robot.home, threads=2)\n",
}


@pytest.mark.parametrize("work", sorted(WORK))
def test_ctrl_c_arrives_within_a_second(work):
    code = ("import sys, time, numpy as np, lookat\n"
            "print('started', flush=True)\n"
            "try:\n" + "".join("    " + line + "\n" for line in WORK[work].splitlines()) +
            "except KeyboardInterrupt:\n"
            "    print('interrupted', time.monotonic(), flush=True)\n"
            "    sys.exit(0)\n"
            "print('finished without the interrupt', flush=True)\n")
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=dict(os.environ))
    assert proc.stdout.readline().strip() == "started"
    time.sleep(3.0)  # well inside the work (it would take minutes)
    assert proc.poll() is None, proc.stderr.read()
    sent = time.monotonic()
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 0, err[-2000:]
    words = out.split()
    assert words[0] == "interrupted", out
    assert float(words[1]) - sent < 1.0, f"the KeyboardInterrupt came {float(words[1]) - sent:.2f} s after Ctrl-C"
