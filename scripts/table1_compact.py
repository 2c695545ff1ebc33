#!/usr/bin/env python3
"""Table 1 as one Markdown line per row, T-10 / T-30 / T-50 in each cell
(no intervals: scripts/table1_markdown.py gives them):
    scripts/table1_compact.py TABLE1_JSON [ROW ...]"""
import sys

import table1_io


def main(argv):
    t = table1_io.load(argv[1])
    rows = argv[2:] or list(t["rows"])
    print("| agent | dT | d_min | %r_T | %stop | accuracy |")
    print("|---|---|---|---|---|---|")
    for label in rows:
        row = t["rows"][label]

        def f(m, d=2):
            return " / ".join(f"{row[k][m]:.{d}f}" for k in ("T-10", "T-30", "T-50"))

        print(f"| {label} | {f('dT')} | {f('d_min')} | {f('r_T', 1)} | {f('stop', 1)} | {f('accuracy', 1)} |")


if __name__ == "__main__":
    main(sys.argv)
