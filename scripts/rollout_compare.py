#!/usr/bin/env python3
"""Complete-episode against n-step rollouts for sub-policy RL, from RL histories:

    scripts/rollout_compare.py DIR > summary.md

DIR holds `<rollout>_<task>_s<seed>.ckpt.history.json` (as the comparison in
results/small/rollouts/README.md names them: episodes, nstep8, nstep16).
Prints, per task, each rollout's validation success (suitable-room and
expert-step spawns) at every evaluation point against environment steps,
and its updates, so that success per environment step can be compared.
"""
import glob
import json
import os
import re
import sys


def main(argv):
    if len(argv) != 2:
        sys.exit("usage: rollout_compare.py DIR")
    runs = {}
    for path in sorted(glob.glob(os.path.join(argv[1], "*.ckpt.history.json"))):
        m = re.match(r"(\w+?)_([a-z-]+)_s(\d+)\.ckpt\.history\.json$", os.path.basename(path))
        if not m:
            continue
        with open(path) as f:
            h = json.load(f)
        runs.setdefault(m.group(2), []).append((m.group(1), int(m.group(3)), h))
    if not runs:
        sys.exit(f"rollout_compare.py: {argv[1]}: no <rollout>_<task>_s<seed>.ckpt.history.json")
    for task in ("exit-room", "find-room", "find-object"):
        if task not in runs:
            continue
        rs = sorted(runs[task], key=lambda r: (r[0] != "episodes", r[0], r[1]))
        evs0 = rs[0][2]["evaluations"]
        n = rs[0][2]["evaluations"][0].get("episodes_suitable_room", "?")
        print(f"### {task} (validation, {n} episodes an evaluation; success %, suitable-room / expert-step)\n")
        print("| rollout | seed | updates | " + " | ".join(f"{e['env_steps'] // 1000}k" for e in evs0) + " |")
        print("|---|---|---|" + "---|" * len(evs0))
        for name, seed, h in rs:
            cells = [f"{e['success_suitable_room']:.1f} / {e['success_expert_step']:.1f}" for e in h["evaluations"]]
            ups = h["updates"][-1]["update"] if h["updates"] else 0
            print(f"| {name} | {seed} | {ups} | " + " | ".join(cells) + " |")
        print()


if __name__ == "__main__":
    main(sys.argv)
