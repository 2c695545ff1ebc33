"""The expert's actions against a random agent from the same EQA spawns:
where each ends up, as the distance to the question's target object (d_T,
metres, EQA's connMap distance) from T-10, T-30 and T-50. Both stop with
the same fixed answer, so only navigation is compared.

    PYTHONPATH=build/release/python /usr/bin/python3 examples/expert_vs_random.py \
        --data out/small/data --split test
Without --data a tiny dataset is built in a temporary directory first.
"""

import argparse
import os
import tempfile
from collections import defaultdict

import numpy as np

import nmc


def run_episode(env, question_id, k, policy):
    _, info = env.reset(options={"question_id": question_id, "k": k})
    d0 = info["distance_m"]
    for t in range(10 ** 6):
        action = policy(t)
        _, _, terminated, truncated, step_info = env.step(action)
        if terminated or truncated:
            return d0, step_info["distance_m"]


def main():
    p = argparse.ArgumentParser(description="expert vs random from the same EQA spawns")
    p.add_argument("--data", help="dataset directory (default: a tiny one, built now)")
    p.add_argument("--split", default="test")
    p.add_argument("--seed", type=int, default=0)
    a = p.parse_args()
    tmp = None
    if a.data is None:
        tmp = tempfile.TemporaryDirectory()
        a.data = os.path.join(tmp.name, "tiny")
        nmc.Dataset.build(a.data, "tiny")
    data = nmc.Dataset.load(a.data)
    env = nmc.EqaEnv(data, split=a.split)
    answer = 3  # stop and answer answers[0]: the same for both agents
    rng = np.random.default_rng(a.seed)
    results = defaultdict(list)
    for q in data.questions(a.split):
        _, actions = data.expert_path(q["id"])
        for spawn in q["spawns"]:
            k, start = spawn["k"], spawn["index"]
            expert = [int(x) for x in actions[start:]]  # the rest of the expert's path
            results["expert", k].append(
                run_episode(env, q["id"], k, lambda t: expert[t] if expert[t] != nmc.STOP
                            else answer))
            results["random", k].append(
                run_episode(env, q["id"], k, lambda t: int(rng.choice(
                    [0, 1, 2, answer], p=[0.5, 0.24, 0.24, 0.02]))))
    print(f"{a.split}: {len(data.questions(a.split))} questions; mean d_0 -> d_T (metres)")
    for agent in ("expert", "random"):
        cells = []
        for k in (10, 30, 50):
            d = np.array(results[agent, k])
            cells.append(f"T-{k}: {d[:, 0].mean():.2f} -> {d[:, 1].mean():.2f}")
        print(f"  {agent:7s} " + "   ".join(cells))


if __name__ == "__main__":
    main()
