#!/usr/bin/env python3
"""Evaluates a shipped lookat policy from Python, on the seeds lookat eval uses, and (with --lookat)
checks rollout by rollout that lookat eval gets the same outcome and steps.

    PYTHONPATH=build/python python3 examples/python/evaluate_shipped.py \
        results/cpu/policies/pick_place_E_E --episodes 50 --lookat build/lookat
"""
import argparse
import csv
import pathlib
import subprocess
import sys
import tempfile

import lookat


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("policy", help="a run directory or an exported policy")
    parser.add_argument("--seed", type=int, default=1000000, help="the first seed (lookat eval's default)")
    parser.add_argument("--episodes", type=int, default=50)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--lookat", help="the lookat binary: also run lookat eval and compare per seed")
    args = parser.parse_args()

    policy = lookat.Policy.load(args.policy)
    seeds = range(args.seed, args.seed + args.episodes)
    result = lookat.evaluate(policy, seeds, workers=args.workers)
    low, high = result["success_ci95"]
    print(f"{policy.task} {policy.space}: success {result['success_rate']:.2f} [{low:.2f}, {high:.2f}] "
          f"over {result['episodes']} rollouts (Python)")
    if not args.lookat:
        return 0
    with tempfile.TemporaryDirectory() as out:
        subprocess.run([args.lookat, "eval", args.policy, "--seed", str(args.seed), "--episodes",
                        str(args.episodes), "--workers", str(args.workers), "--out", out], check=True,
                       stdout=subprocess.DEVNULL)
        with open(pathlib.Path(out) / "rollouts.csv") as f:
            expected = {int(r["seed"]): (r["success"] == "1", int(r["steps"])) for r in csv.DictReader(f)}
    got = {r["seed"]: (r["success"], r["steps"]) for r in result["rollouts"]}
    same = sum(got[s] == expected[s] for s in expected)
    print(f"lookat eval agrees on {same} of {len(expected)} rollouts (success and steps)")
    return 0 if same == len(expected) else 1


if __name__ == "__main__":
    sys.exit(main())
