"""A random policy on a vector environment: success rate of a sub-policy
task (find-room by default) from the paper's suitable-room spawns.

    PYTHONPATH=build/release/python /usr/bin/python3 examples/random_agent.py \
        --data out/small/data --task find-room
Without --data a tiny dataset is built in a temporary directory first.
"""

import argparse
import os
import tempfile

import numpy as np

import nmc


def main():
    p = argparse.ArgumentParser(description="a random agent on a vector environment")
    p.add_argument("--data", help="dataset directory (default: a tiny one, built now)")
    p.add_argument("--task", default="find-room", help="exit-room, find-room or find-object")
    p.add_argument("--split", default="val")
    p.add_argument("--envs", type=int, default=16)
    p.add_argument("--episodes", type=int, default=200)
    p.add_argument("--seed", type=int, default=0)
    a = p.parse_args()
    tmp = None
    if a.data is None:
        tmp = tempfile.TemporaryDirectory()
        a.data = os.path.join(tmp.name, "tiny")
        nmc.Dataset.build(a.data, "tiny")

    env = nmc.make_vec(a.task, a.data, num_envs=a.envs, split=a.split, spawns="suitable-room")
    rng = np.random.default_rng(a.seed)
    env.reset(seed=a.seed)
    episodes = successes = 0
    while episodes < a.episodes:
        # Stop rarely (1 in 20), as a random policy that stopped a quarter of
        # the time would end most episodes at the spawn.
        actions = rng.choice(4, size=a.envs, p=[0.5, 0.225, 0.225, 0.05])
        _, _, terminated, truncated, info = env.step(actions)
        done = terminated | truncated
        episodes += int(done.sum())
        successes += int((info["success"] & done).sum())
    print(f"{a.task} ({a.split}, suitable-room spawns): random agent succeeded in "
          f"{successes} of {episodes} episodes ({100.0 * successes / episodes:.1f}%)")


if __name__ == "__main__":
    main()
