#!/usr/bin/env python3
"""How smoothly each rotation entry of the spaces moves through a dataset (an analysis, not a test):
for every space with rotations and each of its rotation entries, the range over the dataset and
the episodes in which one control step moves the entry by more than a quarter of that range
(after min-max normalisation, which is what the policy sees, such a step is a jump of half the
[-1, 1] interval). A representation that wraps inside the data (Euler's +-pi, the quaternion's
w = 0, axis-angle's pi, or an ill-defined axis near the identity) shows here.

    PYTHONPATH=build/python python3 bench/rotation_continuity.py DATASET.h5 [--json]
"""
import argparse
import json

import numpy as np

import lookat

JUMP = 0.25  # of the entry's range over the dataset


def continuity(path):
    dataset = lookat.Dataset(path)
    robot = lookat.Robot()
    episodes = [dataset.episode(i, images=False)["qpos"] for i in range(len(dataset))]
    rows = []
    for space in lookat.spaces.all():
        if space.rotation == "none":
            continue
        labels = space.labels
        encoded = [np.array([lookat.spaces.encode(space, np.ascontiguousarray(q), robot) for q in e]) for e in episodes]
        every = np.concatenate(encoded)
        low, high = every.min(0), every.max(0)
        width = np.where(high - low > 1e-9, high - low, 1.0)
        jumped = np.array([(np.abs(np.diff(x, axis=0)) / width > JUMP).any(0) for x in encoded])
        for k, label in enumerate(labels):
            if not (label.startswith(("eul", "q_", "aa"))):
                continue
            rows.append({"space": space.name, "entry": label, "low": float(low[k]), "high": float(high[k]),
                         "episodes_with_a_jump": int(jumped[:, k].sum()), "episodes": len(encoded)})
    return rows


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("dataset")
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")
    args = parser.parse_args()
    rows = continuity(args.dataset)
    if args.json:
        print(json.dumps(rows, indent=1))
        return
    print(f"{'space':6} {'entry':10} {'range':>18}  episodes with a step > {JUMP} of the range")
    for r in rows:
        print(f"{r['space']:6} {r['entry']:10} [{r['low']:+.3f}, {r['high']:+.3f}]  {r['episodes_with_a_jump']}/{r['episodes']}")


if __name__ == "__main__":
    main()
