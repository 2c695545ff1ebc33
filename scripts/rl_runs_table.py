#!/usr/bin/env python3
"""The study's table of RL runs: every run's budget and where it ended.

    scripts/rl_runs_table.py RL_DIR > runs.md

One row per RL history in RL_DIR (`*.ckpt.history.json`, as `nmc train rl`
writes them): the model and task, seed, learning rate, rollout (complete
episodes or n-step segments, with n), environment steps, updates, and the
first and last validation evaluation (sub-policies: success from
suitable-room spawns; master and PACMAN: accuracy at T-10 / 30 / 50), so
that budgets can be compared row by row.
"""
import glob
import json
import os
import sys


def val(model, ev):
    if model == "subpolicies":
        return f"{ev.get('success_suitable_room', float('nan')):.1f}"
    return " / ".join(f"{ev[k]['accuracy']:.1f}" for k in ("T-10", "T-30", "T-50") if k in ev)


def main(argv):
    if len(argv) != 2:
        sys.exit("usage: rl_runs_table.py RL_DIR")
    paths = sorted(glob.glob(os.path.join(argv[1], "*.ckpt.history.json")))
    if not paths:
        sys.exit(f"rl_runs_table.py: {argv[1]}: no *.ckpt.history.json")
    tasks = ("exit-room", "find-room", "find-object")
    print("| run | model | seed | lr | rollout | env steps | updates | val start | val end |")
    print("|---|---|---|---|---|---|---|---|---|")
    for path in paths:
        try:
            with open(path) as f:
                h = json.load(f)
            c, model = h["config"], h["model"]
            ups = h["updates"]
            evs = h["evaluations"]
        except (OSError, ValueError, KeyError) as e:
            sys.exit(f"rl_runs_table.py: {path}: not an RL history ({e})")
        name = os.path.basename(path)[: -len(".ckpt.history.json")]
        what = model + (f" {tasks[h['task']]}" if model == "subpolicies" else "")
        lr = c.get("pacman_lr") if model == "pacman" else c.get("lr")
        rollout = c.get("rollout", "episodes")
        if model == "pacman":
            rollout = "episodes"
        elif rollout == "n-step":
            n = c.get("rollout_decisions") if model == "subpolicies" else c.get("master_rollout_decisions")
            rollout = f"n-step (n={n})"
        steps = ups[-1]["env_steps"] if ups else 0
        updates = ups[-1]["update"] if ups else 0
        first = val(model, evs[0]) if evs else "-"
        last = val(model, evs[-1]) if evs else "-"
        print(f"| {name} | {what} | {c.get('seed')} | {lr:g} | {rollout} | {steps:,} | {updates} | "
              f"{first} | {last} |")


if __name__ == "__main__":
    main(sys.argv)
