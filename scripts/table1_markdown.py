#!/usr/bin/env python3
"""Table 1 with its bootstrap intervals as Markdown, from a table1.json that
`nmc eval eqa` wrote:  scripts/table1_markdown.py OUT/eval/table1.json"""
import sys

import table1_io


def cell(col, metric, digits):
    if col is None or metric not in col:
        return "-"
    text = f"{col[metric]:.{digits}f}"
    ci = col.get("ci95", {}).get(metric)
    if ci:
        text += f" [{ci['lo']:.{digits}f}, {ci['hi']:.{digits}f}]"
    return text


def main():
    table = table1_io.load(sys.argv[1])
    ks = ("T-10", "T-30", "T-50")
    print("| agent | T-k | d0 | dT | d_delta | %r_T | %stop | accuracy |")
    print("|---|---|---|---|---|---|---|---|")
    for label, row in table["rows"].items():
        for k in ks:
            col = row.get(k)
            if col is None:
                continue
            print(f"| {label} | {k} | {col['d0']:.2f} | {cell(col, 'dT', 2)} | "
                  f"{cell(col, 'd_delta', 2)} | {cell(col, 'r_T', 1)} | {cell(col, 'stop', 1)} | "
                  f"{cell(col, 'accuracy', 1)} |")


if __name__ == "__main__":
    main()
