#!/usr/bin/env python3
"""A sub-policy variant's runs beside its study's, seed by seed (Markdown).

    scripts/variant_compare.py STUDY VARIANT

STUDY and VARIANT are folders of scripts/pipeline.sh and
scripts/subpolicy_variant.sh. For every task and seed that both hold
(rl/sub_<task>_bc_s<seed>.ckpt.history.json): the validation success from
the expert's step at the run's last evaluation and the mean of its last
three (the runs' own evaluations during RL), the study's and the variant's,
and the mean paired difference over seeds. Then eval_subpolicies_rl.json
of both (the chained seed 1, every validation episode). For each row of
the variant's eval/table1.json, beside the study's row of the same label
(else NMC (BC+A3C)): accuracy
and %r_T per T-k with their bootstrap intervals. For each EQA traces file
of the variant (eval/traces_<row>.json[.gz]), beside the study's of the
same name (else NMC (BC+A3C)'s): the share of actions that were blocked forwards, the
share of episodes with a run of BLOCKED_RUN or more blocked forwards, and
the share with a run of STUCK or more actions that leave the position
unchanged (turns in place included), per T-k.
"""

import glob
import gzip
import json
import os
import re
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import table1_io  # noqa: E402

STUCK = 20  # actions in a row that leave the position unchanged (the demo's "stuck")
BLOCKED_RUN = 10  # blocked forwards in a row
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


def longest_blocked(trace):
    blocked = set(trace["collisions"])
    best = run = 0
    for a in range(len(trace["actions"])):
        run = run + 1 if a in blocked else 0
        best = max(best, run)
    return best


def load_traces(path):
    opener = gzip.open if path.endswith(".gz") else open
    with opener(path, "rt") as f:
        return json.load(f)["traces"]


def stuck_shares(path):
    """Per k: (% of actions blocked, % of episodes with a blocked run, % with a still run, episodes)."""
    by_k = {}
    for t in load_traces(path):
        by_k.setdefault(t["k"], []).append(t)
    out = {}
    for k, ts in sorted(by_k.items()):
        actions = sum(len(t["actions"]) for t in ts)
        out[k] = (100.0 * sum(len(t["collisions"]) for t in ts) / max(1, actions),
                  100.0 * sum(longest_blocked(t) >= BLOCKED_RUN for t in ts) / len(ts),
                  100.0 * sum(longest_still(t) >= STUCK for t in ts) / len(ts), len(ts))
    return out


def cell(r, metric):
    c = r["ci95"][metric]
    return f"{r[metric]:.1f} [{c['lo']:.1f}, {c['hi']:.1f}]"


def main(argv):
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    study, variant = argv[1:]
    a, b = runs(study), runs(variant)
    lines = [f"# {variant} against {study}"]
    if b:
        lines += ["", "Validation success from the expert's step (%), each run's own evaluations during RL.", "",
             "| task | seed | study BC (step 0) | variant BC (step 0) | study last | variant last | "
             "study mean of last 3 | variant mean of last 3 |",
             "|---|---|---|---|---|---|---|---|"]
    for task in TASKS if b else ():
        diffs = []
        for seed in sorted(s for (t, s) in b if t == task):
            if (task, seed) not in a:
                continue
            x, y = a[(task, seed)], b[(task, seed)]
            mx, my = statistics.mean(x[-3:]), statistics.mean(y[-3:])
            diffs.append(my - mx)
            lines.append(f"| {task} | {seed} | {x[0]:.1f} | {y[0]:.1f} | {x[-1]:.1f} | {y[-1]:.1f} | "
                         f"{mx:.1f} | {my:.1f} |")
        if diffs:
            lines.append(f"| {task} | mean variant - study (last 3) | | | | | | {statistics.mean(diffs):+.1f} |")
    ea, eb = (os.path.join(d, "eval_subpolicies_rl.json") for d in (study, variant))
    if os.path.exists(ea) and os.path.exists(eb):
        lines += ["", "Chained seed 1 on every validation episode from the expert's step "
                  "(eval_subpolicies_rl.json), success %:", "", "| task | study | variant | episodes |",
                  "|---|---|---|---|"]
        with open(ea) as f:
            ja = json.load(f)["rl"]
        with open(eb) as f:
            jb = json.load(f)["rl"]
        for task in TASKS:
            lines.append(f"| {task} | {ja[task]['success_pct']:.1f} | {jb[task]['success_pct']:.1f} | "
                         f"{jb[task]['episodes']} |")
    ta, tb = (os.path.join(d, "eval", "table1.json") for d in (study, variant))
    if os.path.exists(ta) and os.path.exists(tb):
        study_rows = table1_io.load(ta)["rows"]
        for label, row in table1_io.load(tb)["rows"].items():
            against = label if label in study_rows else "NMC (BC+A3C)"
            base = study_rows.get(against)
            if base is None:
                continue
            lines += ["", f"Table 1 on {row.get('split', 'test')}: the study's {against} and the variant's "
                      f"{label} (95% bootstrap intervals):", "",
                      "| T-k | study accuracy | variant accuracy | study %r_T | variant %r_T | episodes |",
                      "|---|---|---|---|---|---|"]
            for k in ("T-10", "T-30", "T-50"):
                if k in base and k in row:
                    lines.append(f"| {k} | {cell(base[k], 'accuracy')} | {cell(row[k], 'accuracy')} | "
                                 f"{cell(base[k], 'r_T')} | {cell(row[k], 'r_T')} | {row[k]['count']} |")
    def traces(folder, pattern):
        return sorted(glob.glob(os.path.join(folder, "eval", pattern + ".json")) +
                      glob.glob(os.path.join(folder, "eval", pattern + ".json.gz")))
    for tv in traces(variant, "traces_*"):
        name = re.sub(r"\.json(\.gz)?$", "", os.path.basename(tv))
        found = traces(study, name) or traces(study, "traces_nmc_bc_a3c")
        if not found:
            continue
        sa, sb = stuck_shares(found[0]), stuck_shares(tv)
        lines += ["", f"Collisions and standing still (study: {os.path.basename(found[0])}; variant: "
                  f"{os.path.basename(tv)}), %: "
                  f"blocked forwards among all actions; episodes with {BLOCKED_RUN}+ blocked forwards in a row; "
                  f"episodes with {STUCK}+ actions in a row that leave the position unchanged (turns in place "
                  "included):", "",
                  "| T-k | blocked, study | blocked, variant | blocked runs, study | blocked runs, variant | "
                  "still runs, study | still runs, variant | episodes |", "|---|---|---|---|---|---|---|---|"]
        for k in sorted(set(sa) & set(sb)):
            lines.append(f"| T-{k} | {sa[k][0]:.1f} | {sb[k][0]:.1f} | {sa[k][1]:.1f} | {sb[k][1]:.1f} | "
                         f"{sa[k][2]:.1f} | {sb[k][2]:.1f} | {sb[k][3]} |")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
