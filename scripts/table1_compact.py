#!/usr/bin/env python3
"""Table 1 as one Markdown line per row, T-10 / T-30 / T-50 in each cell
(no intervals: scripts/table1_markdown.py gives them):
    scripts/table1_compact.py TABLE1_JSON [ROW ...]
When the table holds the learned question-only baseline (the row
QUESTION_ONLY, which scripts/pipeline.sh adds), a last column gives each
row's accuracy minus the baseline's at the same T-k."""
import sys

import table1_io

QUESTION_ONLY = "question-only (learned)"
KS = ("T-10", "T-30", "T-50")


def main(argv):
    t = table1_io.load(argv[1])
    rows = argv[2:] or list(t["rows"])
    base = t["rows"].get(QUESTION_ONLY)
    extra = " accuracy - question-only |" if base else ""
    print("| agent | dT | d_min | %r_T | %stop | accuracy |" + extra)
    print("|---|---|---|---|---|---|" + ("---|" if base else ""))
    for label in rows:
        row = t["rows"][label]

        def f(m, d=2):
            return " / ".join(f"{row[k][m]:.{d}f}" for k in KS)

        line = f"| {label} | {f('dT')} | {f('d_min')} | {f('r_T', 1)} | {f('stop', 1)} | {f('accuracy', 1)} |"
        if base:
            line += " " + " / ".join(f"{row[k]['accuracy'] - base[k]['accuracy']:+.1f}" for k in KS) + " |"
        print(line)


if __name__ == "__main__":
    main(sys.argv)
