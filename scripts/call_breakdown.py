#!/usr/bin/env python3
"""Where EQA episodes end, and how their subgoal calls end, from Table 1.

    scripts/call_breakdown.py TABLE1_JSON [--k 50] [ROW ...] > breakdown.md

`nmc eval eqa` keeps, for every episode of every row, the subgoal calls the
master made (task, argument, actions, and how each ended: success, stopped
elsewhere, cap), how the episode ended (answer, cap, master: the master's
decision cap) and the answer (docs/evaluation.md, "Subgoal calls"). For each
row at one spawn distance this prints:

1. where episodes end: the action cap without ever entering the target's
   room, the cap after entering it, an answer outside the target's room, an
   answer inside it (with the accuracy of those), the master's decision cap;
2. the subgoal calls per sub-policy task: how many, and the share that
   succeeded, stopped elsewhere or ran into a cap, with mean actions.

Rates carry 95% Wilson intervals and counts.
"""
import argparse
import sys

import table1_io

from wilson import wilson_cell

TASKS = ("exit-room", "find-room", "find-object")


def share(n, total):
    return f"{wilson_cell(n / total, total)} ({n})" if total else "- (0)"


def column(path, rows, name, k):
    key = f"T-{k}"
    if key not in rows[name]:
        sys.exit(f"call_breakdown.py: {path}: row '{name}' has no {key}")
    e = rows[name][key].get("episodes")
    if not e or "calls" not in e:
        sys.exit(f"call_breakdown.py: {path}: row '{name}' {key} has no subgoal calls "
                 "(made before they were kept: rerun nmc eval eqa)")
    return e


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("table")
    ap.add_argument("rows", nargs="*")
    ap.add_argument("--k", type=int, default=50, help="spawn distance T-k (default 50)")
    a = ap.parse_args()
    try:
        rows = table1_io.load(a.table)["rows"]
    except (OSError, ValueError, KeyError) as e:
        sys.exit(f"call_breakdown.py: {a.table}: not a Table 1 file ({e})")
    names = a.rows or list(rows)
    for name in names:
        if name not in rows:
            sys.exit(f"call_breakdown.py: {a.table}: no row '{name}' (rows: {', '.join(rows)})")

    print(f"Where T-{a.k} episodes end (share of episodes; accuracy of those answering inside):\n")
    print("| agent | episodes | cap, never in the target's room | cap, was in it | "
          "answer outside it | answer inside it | accuracy inside | master's cap |")
    print("|---|---|---|---|---|---|---|---|")
    for name in names:
        e = column(a.table, rows, name, a.k)
        c = e["calls"]
        end, r_t, r_e, ok = c["end"], e["r_T"], e["r_e"], e["correct"]
        n = len(end)
        cap_out = sum(1 for i in range(n) if end[i] == "cap" and not r_e[i])
        cap_in = sum(1 for i in range(n) if end[i] == "cap" and r_e[i])
        out = sum(1 for i in range(n) if end[i] == "answer" and not r_t[i])
        inside = [i for i in range(n) if end[i] == "answer" and r_t[i]]
        right = sum(ok[i] for i in inside)
        master = sum(1 for i in range(n) if end[i] == "master")
        print(f"| {name} | {n} | {share(cap_out, n)} | {share(cap_in, n)} | {share(out, n)} | "
              f"{share(len(inside), n)} | {share(right, len(inside))} | {share(master, n)} |")

    print(f"\nSubgoal calls at T-{a.k} (share of the task's calls; mean actions a call):\n")
    print("| agent | task | calls | success | stopped elsewhere | cap | mean actions |")
    print("|---|---|---|---|---|---|---|")
    for name in names:
        calls = column(a.table, rows, name, a.k)["calls"]["calls"]
        flat = [x for episode in calls for x in episode]
        if not flat:
            print(f"| {name} | (no subgoal calls) | 0 | | | | |")
            continue
        for task in TASKS:
            t = [x for x in flat if x[0] == task]
            if not t:
                continue
            by = {end: sum(1 for x in t if x[3] == end) for end in ("success", "elsewhere", "cap")}
            mean = sum(x[2] for x in t) / len(t)
            print(f"| {name} | {task} | {len(t)} | {share(by['success'], len(t))} | "
                  f"{share(by['elsewhere'], len(t))} | {share(by['cap'], len(t))} | {mean:.1f} |")


if __name__ == "__main__":
    main()
