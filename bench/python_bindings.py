#!/usr/bin/env python3
"""Benchmark of the Python module (not a test): what a Python step costs over C++, and whether the
batch IK scales with threads. Prints one JSON object with the CPU and the threads used.

  vector_env: lookat.make_vec_env(...).step against `lookat bench env` (env::VectorEnv stepped in C++),
              the same environments, threads and actions (each holding its start pose), runs alternating.
  ik_batch:   LookAtSolver.solve_batch of the same targets on 1 and on 2 threads (solves/s).

    PYTHONPATH=build/python python3 bench/python_bindings.py --lookat build/lookat
Run it on a quiet machine.
"""
import argparse
import json
import statistics
import subprocess
import time

import numpy as np

import lookat


def cpu():
    model, flags = "unknown", []
    with open("/proc/cpuinfo") as f:
        for line in f:
            if line.startswith("model name") and model == "unknown":
                model = line.split(":", 1)[1].strip()
            if line.startswith("flags") and not flags:
                flags = [x for x in line.split(":", 1)[1].split() if x.startswith(("avx", "amx", "fma"))]
    return {"model": model, "flags": flags}


def python_env_rate(args):
    envs = lookat.make_vec_env(args.task, args.envs, space=args.space, obs=args.obs, image_size=args.image_size,
                               max_steps=args.steps + 1, threads=args.threads)
    obs, _ = envs.reset(seed=0)
    hold = obs["agent_pos"].copy()
    envs.step(hold)  # warm-up, as lookat bench env does
    t0 = time.perf_counter()
    for _ in range(args.steps - 1):
        envs.step(hold)
    return (args.steps - 1) * args.envs / (time.perf_counter() - t0)


def cpp_env_rate(args):
    out = subprocess.run([args.lookat, "bench", "env", "--task", args.task, "--space", args.space, "--obs", args.obs,
                          "--envs", str(args.envs), "--threads", str(args.threads), "--steps", str(args.steps),
                          "--image-size", str(args.image_size)], check=True, capture_output=True, text=True)
    return json.loads(out.stdout)["env_steps_per_s"]


def ik_rates(n):
    robot = lookat.Robot()
    rng = np.random.default_rng(3)
    qs = []
    for _ in range(n):
        q = robot.home + rng.uniform(-0.25, 0.25, size=lookat.CONFIG_DIM)
        q[[0, 8]] = rng.uniform(-0.1, 0.1, size=2)
        qs.append(robot.clamp(q))
    poses = [robot.fk(q) for q in qs]
    p_m = np.array([p["T_world_tcp"][:3, 3] for p in poses])
    R_m = np.array([p["T_world_tcp"][:3, :3] for p in poses])
    p_v = np.array([p["T_world_cam"][:3, 3] for p in poses])
    solver = lookat.ik.LookAtSolver(robot, restarts=0)
    rates = {}
    for threads in (1, 2, 1, 2):
        t0 = time.perf_counter()
        solver.solve_batch(p_m, R_m, p_v, robot.home, threads=threads)
        rates.setdefault(threads, []).append(n / (time.perf_counter() - t0))
    return {str(t): max(r) for t, r in rates.items()}


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--lookat", default="build/lookat", help="the lookat binary (for lookat bench env)")
    parser.add_argument("--task", default="pick_place")
    parser.add_argument("--space", default="L_E")
    parser.add_argument("--obs", default="image")
    parser.add_argument("--envs", type=int, default=4)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--steps", type=int, default=150)
    parser.add_argument("--image-size", type=int, default=96)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--ik-targets", type=int, default=400)
    args = parser.parse_args()
    python, cpp = [], []
    for _ in range(args.repeats):  # alternating, so drift hits both
        cpp.append(cpp_env_rate(args))
        python.append(python_env_rate(args))
    ik = ik_rates(args.ik_targets)
    result = {
        "bench": "python_bindings", "cpu": cpu(), "threads": args.threads,
        "vector_env": {"task": args.task, "space": args.space, "obs": args.obs, "envs": args.envs,
                       "image_size": args.image_size, "steps": args.steps,
                       "cpp_env_steps_per_s": [round(x, 1) for x in cpp],
                       "python_env_steps_per_s": [round(x, 1) for x in python],
                       "python_overhead": round(statistics.median(cpp) / statistics.median(python) - 1, 4)},
        "ik_batch": {"targets": args.ik_targets, "restarts": 0, "solves_per_s": {t: round(r) for t, r in ik.items()},
                     "speedup_2_over_1": round(ik["2"] / ik["1"], 3)},
    }
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
