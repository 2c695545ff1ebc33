#!/usr/bin/env python3
"""The layer check (ctest `layers`; docs/architecture.md, "Layers").

Data flows one way: core <- sim <- render <- env <- expert <- eqa <- task
form the LibTorch-free library; nn <- agent <- dist <- {train, eval} the LibTorch
one; apps/, python/, bench/ and fuzz/ sit on top. A file may include its
own module and modules below it; train and eval are siblings and never
include each other; nothing below nn includes LibTorch.

    scripts/check_layers.py [ROOT]     exit 1 and list every violation
Test files (*_test.cc, test_*.h) follow the same rules, except that a test
of train/ or eval/ may use the other's public functions to check a result.
"""

import os
import re
import sys

RANK = {"core": 0, "sim": 1, "render": 2, "env": 3, "expert": 4, "eqa": 5, "task": 6,
        "nn": 7, "agent": 8, "dist": 9, "train": 10, "eval": 10}
TOP = 11  # apps, python, bench, fuzz
TORCH_FREE = {m for m, r in RANK.items() if r < RANK["nn"]}
INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]([^>"]+)[>"]', re.M)


def module_of(rel):
    parts = rel.split(os.sep)
    if parts[:2] == ["src", "nmc"] and len(parts) > 3:
        return parts[2]
    return None


def is_test(rel):
    name = os.path.basename(rel)
    return name.endswith("_test.cc") or name.startswith("test_")


def check(root):
    bad = []
    for top in ("src", "apps", "python", "bench", "fuzz"):
        for dirpath, _, files in os.walk(os.path.join(root, top)):
            for fn in files:
                if not fn.endswith((".h", ".cc")):
                    continue
                path = os.path.join(dirpath, fn)
                rel = os.path.relpath(path, root)
                mod = module_of(rel)
                if top == "src" and mod is None:
                    continue
                if mod is not None and mod not in RANK:
                    bad.append(f"{rel}: module '{mod}' is not in the layer table (scripts/check_layers.py)")
                    continue
                rank = RANK[mod] if mod else TOP
                with open(path, encoding="utf-8", errors="replace") as f:
                    text = f.read()
                for inc in INCLUDE.findall(text):
                    if mod in TORCH_FREE and inc.startswith("torch/"):
                        bad.append(f"{rel}: includes <{inc}> below nn/")
                    m = re.match(r"nmc/([a-z_]+)/", inc)
                    if not m:
                        continue
                    dep = m.group(1)
                    if dep not in RANK:
                        bad.append(f"{rel}: includes {inc} of unknown module '{dep}'")
                        continue
                    if mod is None or dep == mod:
                        continue
                    if RANK[dep] > rank:
                        bad.append(f"{rel}: {mod}/ includes {inc}, a layer above it")
                    elif RANK[dep] == rank and not is_test(rel):
                        bad.append(f"{rel}: {mod}/ includes {inc}; {mod} and {dep} are siblings")
    return bad


def main(argv):
    root = argv[1] if len(argv) > 1 else os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
    bad = check(root)
    for b in bad:
        print(b)
    print(f"check_layers: {len(bad)} violation(s)")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
