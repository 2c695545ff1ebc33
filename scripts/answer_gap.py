#!/usr/bin/env python3
"""Where an agent's accuracy is lost: navigation or answering.

    scripts/answer_gap.py TABLE1_JSON [ROW ...] > gap.md

For each row of Table 1 (`nmc eval eqa`'s table1.json, which keeps every
episode's values) and each spawn distance, the accuracy of the episodes that
end in the target's room (r_T) and of those that do not, and of those that
end within 1 m and 2 m of the target (dT), each with its episode count and a
95% Wilson interval. The oracle row (the expert's path and the same VQA) is
the ceiling the answering model reaches from the expert's last frames.
"""
import sys

import table1_io

from wilson import wilson_cell


def cell(correct, mask):
    picked = [c for c, m in zip(correct, mask) if m]
    n = len(picked)
    if n == 0:
        return "- (0)"
    return f"{wilson_cell(sum(picked) / n, n)} ({n})"


def main(argv):
    if len(argv) < 2:
        sys.exit("usage: answer_gap.py TABLE1_JSON [ROW ...]")
    path = argv[1]
    try:
        table = table1_io.load(path)
        rows = table["rows"]
    except (OSError, ValueError, KeyError) as e:
        sys.exit(f"answer_gap.py: {path}: not a Table 1 file ({e})")
    names = argv[2:] or list(rows)
    for name in names:
        if name not in rows:
            sys.exit(f"answer_gap.py: {path}: no row '{name}' (rows: {', '.join(rows)})")
    print("| agent | T-k | all | ends in the target's room | does not | dT < 1 m | dT < 2 m |")
    print("|---|---|---|---|---|---|---|")
    for name in names:
        for k in sorted((k for k in rows[name] if k.startswith("T-")), key=lambda s: int(s[2:])):
            e = rows[name][k].get("episodes")
            if not e or "correct" not in e:
                sys.exit(f"answer_gap.py: {path}: row '{name}' {k} has no per-episode values")
            c, r, d = e["correct"], e["r_T"], e["dT"]
            print(f"| {name} | {k[2:]} | {cell(c, [True] * len(c))} | {cell(c, r)} | "
                  f"{cell(c, [not x for x in r])} | {cell(c, [x < 1.0 for x in d])} | "
                  f"{cell(c, [x < 2.0 for x in d])} |")


if __name__ == "__main__":
    main(sys.argv)
