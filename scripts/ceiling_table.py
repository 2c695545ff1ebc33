#!/usr/bin/env python3
"""The ceiling table: NMC with one part made ideal, from one Table 1.

    scripts/ceiling_table.py TABLE1_JSON[.gz] [ROW ...] > ceiling.md

The rows are those scripts/ceiling.sh adds with `nmc eval eqa` (the trained
master or the expert master, on the trained or ideal sub-policies, and the
trained agent with more actions); any Table 1 row that kept its episodes'
subgoal calls works. For each row and spawn distance it prints accuracy,
%r_T (ends in the target's room), %r_e (ever entered it), dT (metres to the
target at the end), %stop (answered before a cap) and how the episodes end:
at a cap (the action cap or the master's decision cap), answered outside the
target's room, answered inside it. A second table gives 95% Wilson intervals
of accuracy and %r_T with the episode counts.
"""
import argparse
import sys

import table1_io

from wilson import wilson_cell

KS = (10, 30, 50)


def endings(e):
    """(cap, answered outside, answered inside) shares in percent."""
    end, r_t = e["calls"]["end"], e["r_T"]
    n = len(end)
    cap = sum(1 for x in end if x != "answer")
    out = sum(1 for i in range(n) if end[i] == "answer" and not r_t[i])
    inside = sum(1 for i in range(n) if end[i] == "answer" and r_t[i])
    return tuple(100.0 * v / n for v in (cap, out, inside)) if n else (0, 0, 0)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("table")
    ap.add_argument("rows", nargs="*")
    a = ap.parse_args()
    try:
        t = table1_io.load(a.table)
        rows = t["rows"]
    except (OSError, ValueError, KeyError) as e:
        sys.exit(f"ceiling_table.py: {a.table}: not a Table 1 file ({e})")
    names = a.rows or list(rows)
    for name in names:
        if name not in rows:
            sys.exit(f"ceiling_table.py: {a.table}: no row '{name}' (rows: {', '.join(rows)})")
        for k in KS:
            col = rows[name].get(f"T-{k}", {})
            if "calls" not in col.get("episodes", {}):
                sys.exit(f"ceiling_table.py: {a.table}: row '{name}' T-{k} kept no subgoal calls")

    def cells(name, f, d=1):
        return " / ".join(f"{f(rows[name][f'T-{k}']):.{d}f}" for k in KS)

    split = {rows[n].get("split", t.get("split", "?")) for n in names}
    print(f"Split {', '.join(sorted(split))}; each cell T-10 / T-30 / T-50.\n")
    print("| row | accuracy | %r_T | %r_e | dT (m) | %stop | ends at a cap | "
          "answers outside the target's room | answers inside it |")
    print("|---|---|---|---|---|---|---|---|---|")
    for name in names:
        ends = {k: endings(rows[name][f"T-{k}"]["episodes"]) for k in KS}
        end_cells = [" / ".join(f"{ends[k][j]:.1f}" for k in KS) for j in range(3)]
        print(f"| {name} | {cells(name, lambda c: c['accuracy'])} | "
              f"{cells(name, lambda c: c['r_T'])} | {cells(name, lambda c: c['r_e'])} | "
              f"{cells(name, lambda c: c['dT'], 2)} | {cells(name, lambda c: c['stop'])} | "
              f"{' | '.join(end_cells)} |")

    print("\n95% Wilson intervals (episodes):\n")
    print("| row | k | episodes | accuracy | %r_T |")
    print("|---|---|---|---|---|")
    for name in names:
        for k in KS:
            e = rows[name][f"T-{k}"]["episodes"]
            n = len(e["correct"])
            acc = sum(e["correct"]) / n if n else 0
            r_t = sum(1 for x in e["r_T"] if x) / n if n else 0
            print(f"| {name} | T-{k} | {n} | {wilson_cell(acc, n) if n else '-'} | "
                  f"{wilson_cell(r_t, n) if n else '-'} |")


if __name__ == "__main__":
    main()
