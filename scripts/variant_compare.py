#!/usr/bin/env python3
"""A sub-policy variant's runs beside its study's, seed by seed (Markdown).

    scripts/variant_compare.py STUDY VARIANT

STUDY and VARIANT are folders of scripts/pipeline.sh and
scripts/subpolicy_variant.sh. For every task and seed that both hold
(rl/sub_<task>_bc_s<seed>.ckpt.history.json): the validation success from
the expert's step at the run's last evaluation and the mean of its last
three (the runs' own evaluations during RL), the study's and the variant's,
and the mean paired difference over seeds. Then eval_subpolicies_rl.json
of both (the chained seed 1, every validation episode). For each EQA
traces file of the variant (eval/traces_<row>.json), beside the study's
NMC (BC+A3C) traces: the share of episodes with a run of STUCK or more
actions that do not move the agent, per T-k.
"""

import glob
import json
import os
import re
import statistics
import sys

STUCK = 20  # actions in a row that leave the position unchanged (the demo's "stuck")
TASKS = ("exit-room", "find-room", "find-object")


def evaluations(path):
    with open(path) as f:
        return [e["success_expert_step"] for e in json.load(f)["evaluations"]]


def runs(folder):
    out = {}
    for p in glob.glob(os.path.join(folder, "rl", "sub_*_bc_s*.ckpt.history.json")):
        m = re.search(r"sub_(.+)_bc_s(\d+)\.ckpt\.history\.json$", p)
        out[(m.group(1), int(m.group(2)))] = evaluations(p)
    return out


def longest_still(trace):
    """The longest run of actions after which the position is unchanged."""
    best = run = 0
    poses = trace["poses"]
    for a in range(1, len(poses)):
        same = poses[a][0] == poses[a - 1][0] and poses[a][1] == poses[a - 1][1]
        run = run + 1 if same else 0
        best = max(best, run)
    return best


def stuck_shares(path):
    with open(path) as f:
        traces = json.load(f)["traces"]
    by_k = {}
    for t in traces:
        by_k.setdefault(t["k"], []).append(longest_still(t) >= STUCK)
    return {k: (100.0 * sum(v) / len(v), len(v)) for k, v in sorted(by_k.items())}


def main(argv):
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    study, variant = argv[1:]
    a, b = runs(study), runs(variant)
    lines = [f"# {variant} against {study}", "",
             "Validation success from the expert's step (%), each run's own evaluations during RL.", "",
             "| task | seed | study last | variant last | study mean of last 3 | variant mean of last 3 |",
             "|---|---|---|---|---|---|"]
    for task in TASKS:
        diffs = []
        for seed in sorted(s for (t, s) in b if t == task):
            if (task, seed) not in a:
                continue
            x, y = a[(task, seed)], b[(task, seed)]
            mx, my = statistics.mean(x[-3:]), statistics.mean(y[-3:])
            diffs.append(my - mx)
            lines.append(f"| {task} | {seed} | {x[-1]:.1f} | {y[-1]:.1f} | {mx:.1f} | {my:.1f} |")
        if diffs:
            lines.append(f"| {task} | mean variant - study (last 3) | | | | {statistics.mean(diffs):+.1f} |")
    lines += ["", "Chained seed 1 on every validation episode from the expert's step "
              "(eval_subpolicies_rl.json), success %:", "", "| task | study | variant | episodes |", "|---|---|---|---|"]
    ea, eb = (os.path.join(d, "eval_subpolicies_rl.json") for d in (study, variant))
    if os.path.exists(ea) and os.path.exists(eb):
        with open(ea) as f:
            ja = json.load(f)["rl"]
        with open(eb) as f:
            jb = json.load(f)["rl"]
        for task in TASKS:
            lines.append(f"| {task} | {ja[task]['success_pct']:.1f} | {jb[task]['success_pct']:.1f} | "
                         f"{jb[task]['episodes']} |")
    for tv in sorted(glob.glob(os.path.join(variant, "eval", "traces_*.json"))):
        ts = os.path.join(study, "eval", "traces_nmc_bc_a3c.json")
        if not os.path.exists(ts):
            continue
        sa, sb = stuck_shares(ts), stuck_shares(tv)
        lines += ["", f"Episodes with {STUCK}+ actions in a row that do not move the agent "
                  f"(study: NMC (BC+A3C); variant: {os.path.basename(tv)}), %:", "",
                  "| T-k | study | variant | episodes |", "|---|---|---|---|"]
        for k in sorted(set(sa) & set(sb)):
            lines.append(f"| T-{k} | {sa[k][0]:.1f} | {sb[k][0]:.1f} | {sb[k][1]} |")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
