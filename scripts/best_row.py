#!/usr/bin/env python3
"""The best agent row on validation, by T-30 + T-50 accuracy (the
shipped models and the demo move to it), as scripts/beyond.sh's `select`
step chooses it:

    scripts/best_row.py [--clean-val] VAL_TABLE1_JSON CANDIDATES_TSV STUDY > best.json

CANDIDATES_TSV has one row a line: its label, then the `nmc eval eqa` flags
that ran it, tab-separated. The output names the row, its agent and model
files (relative to STUDY, else absolute, as `nmc models ship --best-file`
takes them),
every candidate's validation accuracies with the question count, and the
`nmc models ship` line that ships it. Ties go to the earlier candidate (the
paper rows come first).

--clean-val: the choice is made on episodes no candidate's answering model
saw. Each candidate's VQA model (its --vqa) must have picked its epoch on
held-out train houses (train vqa --set held_out_train_houses=N, which also
refuses agent traces of val questions), as its report <vqa>.json records;
one that picked it on val, or whose report is missing, is refused."""
import json
import os
import shlex
import sys

import table1_io

PAPER_ROWS = ("NMC (BC+A3C)", "PACMAN (BC+REINFORCE)")  # shipped as nmc_rl_* and pacman_rl
FLAG_ROLES = {"--master": "master", "--subpolicies": "subpolicies", "--pacman": "pacman", "--vqa": "vqa"}


def fail(msg):
    sys.exit(f"best_row: {msg}")


def check_clean(label, flags, cand_path, n):
    """Refuses a candidate whose VQA model chose its epoch on val."""
    if "--vqa" not in flags:
        fail(f"{cand_path}:{n}: '{label}' names no --vqa: whether its answers saw val cannot be told")
    vqa = flags[flags.index("--vqa") + 1]
    try:
        report = json.load(open(vqa + ".json"))
    except OSError:
        fail(f"{cand_path}:{n}: '{label}': {vqa}.json (its VQA model's report) is missing: "
             "whether it saw val cannot be told")
    if report.get("config", {}).get("held_out_train_houses", 0) <= 0:
        fail(f"{cand_path}:{n}: '{label}': {vqa} picked its epoch on val, the episodes the best row is "
             "chosen on (train it with --set held_out_train_houses=N)")


def main(argv):
    argv = list(argv)
    clean = "--clean-val" in argv
    if clean:
        argv.remove("--clean-val")
    if len(argv) != 4:
        fail("usage: scripts/best_row.py [--clean-val] VAL_TABLE1_JSON CANDIDATES_TSV STUDY")
    table_path, cand_path, study = argv[1:]
    table = table1_io.load(table_path)
    if table.get("split", "val") != "val":
        fail(f"{table_path} is Table 1 on {table['split']}, not val: the choice is made on validation")
    rows = table["rows"]
    scores, cands = {}, []
    for n, line in enumerate(open(cand_path), 1):
        f = line.rstrip("\n").split("\t")
        if not f[0]:
            continue
        label, flags = f[0], f[1:]
        if clean:
            check_clean(label, flags, cand_path, n)
        if label not in rows:
            fail(f"{cand_path}:{n}: '{label}' is not a row of {table_path} (run it on val first)")
        acc = {k: rows[label][k]["accuracy"] for k in ("T-30", "T-50")}
        scores[label] = {**acc, "sum": acc["T-30"] + acc["T-50"], "questions": rows[label]["T-30"]["count"]}
        cands.append((label, flags))
    if not cands:
        fail(f"{cand_path} has no candidate")
    best_label, best_flags = max(cands, key=lambda c: (scores[c[0]]["sum"], -cands.index(c)))
    files, agent = {}, None
    for i, flag in enumerate(best_flags):
        if flag == "--model":
            agent = best_flags[i + 1]
        elif flag in FLAG_ROLES:
            rel = os.path.relpath(best_flags[i + 1], study)
            if rel.startswith(".."):  # outside the study: models ship takes it as it is
                rel = os.path.abspath(best_flags[i + 1])
            if not (flag == "--vqa" and rel == "vqa.ckpt"):  # the study's own: shipped as "vqa"
                files[FLAG_ROLES[flag]] = rel
    if agent not in ("nmc", "pacman"):
        fail(f"'{best_label}' runs agent {agent}, not nmc or pacman")
    ship = ["nmc", "models", "ship", "--study", study]
    if best_label not in PAPER_ROWS:  # those are shipped anyway
        test_table = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(table_path))), "eval", "table1.json")
        ship += ["--table", test_table, "--best", best_label, "--best-agent", agent, "--best-file"]
        ship += [f"{r}={p}" for r, p in sorted(files.items())]
    out = {"label": best_label, "agent": agent, "files": files,
           "chosen_by": "T-30 + T-50 accuracy on val (scripts/best_row.py)" +
                        (", on episodes no candidate's VQA saw (--clean-val)" if clean else ""),
           "validation": scores, "ship": " ".join(shlex.quote(a) for a in ship)}
    json.dump(out, sys.stdout, indent=1)
    print()


if __name__ == "__main__":
    main(sys.argv)
