#!/usr/bin/env python3
"""Every round of DAgger runs as a Markdown table (nmc train dagger writes <out>.json).

    scripts/dagger_rounds.py RUN.ckpt.json [NAME=RUN2.ckpt.json ...]

Per round: beta, environment steps, the share of the agent's choices the
teacher agreed with (round 0: the teacher against the expert paths' own
labels), the aggregate's size, the last retraining epoch's loss, and the
greedy validation score: for sub-policies the success per spawn mode and
task with, in brackets, the share of episodes that stopped in the wrong
place; for the master and PACMAN the share of episodes ending in the
target's room (%r_T) per T-k with, in brackets, dT (m) and the share of
episodes the agent ended itself (%stop). The kept round is
bold.
"""
import json
import sys

TASKS = ("exit-room", "find-room", "find-object")
MODES = ("expert-step", "suitable-room")


def eqa_table(name, path, r):
    ks = sorted((k for k in r["rounds"][0]["val"] if k.startswith("T-")), key=lambda k: int(k[2:]))
    print(f"**{name}** (`{path.split('/')[-1]}`; {r['config'].get('model')}, planner teacher; "
          f"{r['env_steps']:,} env steps in all; kept round {r['kept']})\n")
    print("| round | beta | env steps | agreement | aggregate | train loss | mean %r_T | "
          + " | ".join(f"{k} %r_T (dT, %stop)" for k in ks) + " |")
    print("|" + "---|" * (7 + len(ks)))
    for d in r["rounds"]:
        v = d["val"]
        mean = f"{v['mean_r_T_pct']:.1f}"
        if d["iteration"] == r["kept"]:
            mean = f"**{mean}**"
        loss = "-" if d["iteration"] == 0 else f"{d['train_loss']:.3f}"
        cells = [f"{v[k]['r_T_pct']:.1f} ({v[k]['dT']:.2f}, {v[k]['stop_pct']:.0f})" for k in ks]
        print(f"| {d['iteration']} | {d['beta']:.3f} | {d['env_steps']:,} | {d['agreement']:.3f} | "
              f"{d['aggregate']:,} | {loss} | {mean} | " + " | ".join(cells) + " |")
    print()


def table(name, path):
    with open(path) as f:
        r = json.load(f)
    if r["config"].get("model", "subpolicies") != "subpolicies":
        return eqa_table(name, path, r)
    cols = [f"{m} {t}" for m in MODES for t in TASKS]
    print(f"**{name}** (`{path.split('/')[-1]}`; teacher {r['config'].get('teacher', 'greedy')}, "
          f"relabel_expert_paths {str(r['config'].get('relabel_expert_paths', False)).lower()}; "
          f"{r['env_steps']:,} env steps in all; kept round {r['kept']})\n")
    print("| round | beta | env steps | agreement | aggregate | train loss | mean | " + " | ".join(cols) + " |")
    print("|" + "---|" * (7 + len(cols)))
    for d in r["rounds"]:
        v = d["val"]
        cells = [f"{v[m][t]['success_pct']:.1f} ({v[m][t]['stop_elsewhere_pct']:.0f})" for m in MODES for t in TASKS]
        mean = f"{v['mean_success_pct']:.1f}"
        if d["iteration"] == r["kept"]:
            mean = f"**{mean}**"
        loss = "-" if d["iteration"] == 0 else f"{d['train_loss']:.3f}"
        print(f"| {d['iteration']} | {d['beta']:.3f} | {d['env_steps']:,} | {d['agreement']:.3f} | "
              f"{d['aggregate']:,} | {loss} | {mean} | " + " | ".join(cells) + " |")
    print()


def main(argv):
    if len(argv) < 2:
        sys.exit(__doc__)
    for a in argv[1:]:
        name, _, path = a.rpartition("=")
        table(name or "DAgger", path)


if __name__ == "__main__":
    main(sys.argv)
