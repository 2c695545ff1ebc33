#!/usr/bin/env python3
"""Rows trained again beside the committed rows of the same labels (Markdown).

    scripts/rerun_compare.py COMMITTED_TABLE1 RERUN_TABLE1 [--merged OUT_TABLE1]

For every row of RERUN_TABLE1 that COMMITTED_TABLE1 also holds: accuracy,
%r_T and dT per T-k, committed and rerun, with their 95% bootstrap
intervals. --merged writes COMMITTED_TABLE1's rows plus the rerun rows as
"<label>, rerun" (with their per-episode sidecar), so that `nmc eval
compare` pairs a rerun row with any committed row of the same questions.
"""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import table1_io  # noqa: E402

KS = ("T-10", "T-30", "T-50")


def cell(r, metric):
    c = r["ci95"][metric]
    return f"{r[metric]:.1f} [{c['lo']:.1f}, {c['hi']:.1f}]"


def main(argv):
    args = argv[1:]
    merged = None
    if "--merged" in args:
        i = args.index("--merged")
        merged = args[i + 1]
        args = args[:i] + args[i + 2:]
    if len(args) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    committed, rerun = (table1_io.load(p) for p in args)
    lines = ["| row | T-k | accuracy, committed | accuracy, rerun | %r_T, committed | %r_T, rerun | "
             "dT (m), committed | dT (m), rerun | episodes |", "|---|---|---|---|---|---|---|---|---|"]
    for label, row in rerun["rows"].items():
        old = committed["rows"].get(label)
        if old is None:
            continue
        for k in KS:
            if k in row and k in old:
                lines.append(f"| {label} | {k} | {cell(old[k], 'accuracy')} | {cell(row[k], 'accuracy')} | "
                             f"{cell(old[k], 'r_T')} | {cell(row[k], 'r_T')} | {cell(old[k], 'dT')} | "
                             f"{cell(row[k], 'dT')} | {row[k]['count']} |")
    print("\n".join(lines))
    if merged:
        os.makedirs(os.path.dirname(os.path.abspath(merged)), exist_ok=True)
        for label, row in rerun["rows"].items():
            committed["rows"][label + ", rerun"] = row
        table1_io.save(merged, committed)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
