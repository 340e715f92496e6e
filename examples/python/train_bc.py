#!/usr/bin/env python3
"""The whole loop in Python: behaviour cloning in PyTorch on a lookat dataset, evaluated in a lookat
VectorEnv. A small MLP maps the privileged observation (the robot in a space and the task's objects)
to the next action in that space; it is a baseline for the loop, not lookat's diffusion policy.

    build/lookat collect --task pick_place --episodes 20 --out /tmp/pp.h5
    PYTHONPATH=build/python python3 examples/python/train_bc.py /tmp/pp.h5 --space L_E --steps 3000
"""
import argparse
import sys

import numpy as np
import torch

import lookat


def frames(dataset, space):
    """(observations, actions) of every step of every demonstration, in the space."""
    observations, actions = [], []
    for demo in (dataset.episode(i, images=False) for i in range(len(dataset))):
        agent = np.array([lookat.spaces.encode(space, q) for q in demo["qpos"]])
        observations.append(np.hstack([agent, demo["object"]]))
        actions.append(np.array([lookat.spaces.encode(space, c) for c in demo["actions"]]))
    return np.vstack(observations), np.vstack(actions)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("dataset")
    parser.add_argument("--space", default="L_E")
    parser.add_argument("--steps", type=int, default=3000, help="gradient steps")
    parser.add_argument("--episodes", type=int, default=10, help="evaluation rollouts")
    parser.add_argument("--envs", type=int, default=5, help="environments stepped together")
    parser.add_argument("--max-steps", type=int, default=0, help="control steps per rollout (0: the task's limit)")
    parser.add_argument("--seed", type=int, default=1000000, help="first evaluation seed")
    args = parser.parse_args()
    torch.manual_seed(0)

    dataset = lookat.Dataset(args.dataset)
    x, y = frames(dataset, args.space)
    x_mean, x_std = x.mean(0), x.std(0) + 1e-6
    y_mean, y_std = y.mean(0), y.std(0) + 1e-6
    xs = torch.tensor((x - x_mean) / x_std, dtype=torch.float32)
    ys = torch.tensor((y - y_mean) / y_std, dtype=torch.float32)
    net = torch.nn.Sequential(torch.nn.Linear(x.shape[1], 256), torch.nn.ReLU(), torch.nn.Linear(256, 256),
                              torch.nn.ReLU(), torch.nn.Linear(256, y.shape[1]))
    optimiser = torch.optim.Adam(net.parameters(), lr=1e-3)
    for step in range(args.steps):
        batch = torch.randint(0, len(xs), (256,))
        loss = torch.nn.functional.mse_loss(net(xs[batch]), ys[batch])
        optimiser.zero_grad()
        loss.backward()
        optimiser.step()
        if step % max(1, args.steps // 5) == 0 or step == args.steps - 1:
            print(f"step {step + 1}/{args.steps}: loss {loss.item():.4f}", flush=True)

    envs = lookat.make_vec_env(dataset.task, args.envs, space=args.space, obs="privileged",
                               max_steps=args.max_steps)
    obs, info = envs.reset(seed=args.seed)
    wanted = range(args.seed, args.seed + args.episodes)  # envs.reset starts env i at seed + i, then seed + i + envs
    outcomes = {}
    while not all(s in outcomes for s in wanted):
        state = np.hstack([obs["agent_pos"], obs["environment_state"]])
        with torch.no_grad():
            action = net(torch.tensor((state - x_mean) / x_std, dtype=torch.float32)).numpy() * y_std + y_mean
        seeds = info["seed"].copy()
        obs, reward, terminated, truncated, info = envs.step(action.astype(np.float64))
        for i in np.flatnonzero(terminated | truncated):
            outcomes.setdefault(int(seeds[i]), bool(terminated[i]))
    successes = sum(outcomes[s] for s in wanted)
    print(f"{dataset.task} {args.space} BC: success {successes}/{args.episodes} in a lookat VectorEnv")
    return 0


if __name__ == "__main__":
    sys.exit(main())
