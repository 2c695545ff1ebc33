#!/usr/bin/env python3
"""The learning-rate sweep's table (scripts/lr_sweep.sh):

    scripts/lr_sweep_summary.py SWEEP_DIR > summary.md

For every RL history in SWEEP_DIR (master_lr*.ckpt.history.json,
pacman_lr*.ckpt.history.json): the validation accuracy at T-10/30/50 at the
start and at the end of the run, its best evaluation, the updates and env
steps, and which rate each agent keeps: the best mean over T-10/30/50 at
the end of the run (ties: the smaller rate).
"""
import glob
import json
import os
import sys


def mean_acc(ev):
    ks = [k for k in ("T-10", "T-30", "T-50") if k in ev]
    return sum(ev[k]["accuracy"] for k in ks) / len(ks) if ks else float("nan")


def main(argv):
    if len(argv) != 2:
        sys.exit("usage: lr_sweep_summary.py SWEEP_DIR")
    d = argv[1]
    runs = {}
    for path in sorted(glob.glob(os.path.join(d, "*_lr*.ckpt.history.json"))):
        name = os.path.basename(path)[: -len(".ckpt.history.json")]
        agent, lr = name.split("_lr", 1)
        try:
            with open(path) as f:
                h = json.load(f)
            evs = h["evaluations"]
            updates = h["updates"][-1]["update"] if h["updates"] else 0
        except (OSError, ValueError, KeyError, IndexError) as e:
            sys.exit(f"lr_sweep_summary.py: {path}: not an RL history ({e})")
        if not evs:
            sys.exit(f"lr_sweep_summary.py: {path}: no evaluations")
        runs.setdefault(agent, []).append((float(lr), lr, evs, updates))
    if not runs:
        sys.exit(f"lr_sweep_summary.py: {d}: no *_lr*.ckpt.history.json")
    print("| agent | lr | updates | env steps | val accuracy T-10 / 30 / 50, start | end | "
          "best mean (at env steps) |")
    print("|---|---|---|---|---|---|---|")
    keep = {}
    for agent, rs in sorted(runs.items()):
        for lr_v, lr, evs, updates in sorted(rs):
            a, z = evs[0], evs[-1]
            fmt = lambda e: " / ".join(f"{e[k]['accuracy']:.1f}" for k in ("T-10", "T-30", "T-50") if k in e)
            best = max(evs, key=mean_acc)
            print(f"| {agent} | {lr} | {updates} | {z['env_steps']:,} | {fmt(a)} | {fmt(z)} | "
                  f"{mean_acc(best):.1f} ({best['env_steps']:,}) |")
        top = max(rs, key=lambda r: (round(mean_acc(r[2][-1]), 6), -r[0]))
        keep[agent] = top[1]
    print()
    for agent, lr in sorted(keep.items()):
        print(f"- {agent}: keeps lr {lr} (best mean validation accuracy over T-10/30/50 at the end)")


if __name__ == "__main__":
    main(sys.argv)
