#!/usr/bin/env python3
"""Committed results match the code, or say why not (ctest results.provenance).

    scripts/check_results.py [REPO [NMC]]

Every results/<dir>/ (one level down too: results/small/rollouts/) that
holds a PROVENANCE.json is checked:

- "commit": the commit whose code made the result must be an ancestor of
  HEAD (or HEAD itself): a result from a commit not in this history cannot
  be remade from it;
- "current": true claims that the code and the pipeline settings that made
  it still give it. When false, the README.md beside it must say so in a
  line starting "> Older than the code:" with the reason, so that a reader
  knows which figures predate which change (summary.md serves where there
  is no README.md).

- "not_reproduced" (optional): the rows a rerun of the same commands does
  not give to the digit; the README.md must then have a line starting
  "> Not reproduced:" that names each of them and says why.

- no page, log or README under results/ (.md, .txt, .html) names a path
  of the machine that made it (/root/, /home/, /tmp/).

- "stages" (optional): each training stage's command and the record of the
  settings it ran with, [{"name", "record", "field", "args"}]: `nmc ARGS
  --print-config` prints what today's code resolves for the same command
  (its flags and every default), and every field must equal the recorded
  one (`record`'s `field`, e.g. pacman_train.json's "config"), except the
  sizes a run takes from its data (DATA_SIZED) and fields added since the
  record whose value today is the one that keeps the old behaviour
  (ADDED). A changed default fails,
  naming the stage and the field. Needs the nmc binary: the second
  argument, or $NMC, or build/release/apps/nmc/nmc (skipped with a note
  when none is there).

Every Table 1 under results/ (table1*.json) must read whole with its
per-episode sidecar (scripts/table1_io.py), and every checkpoint archive
(ckpt/ARCHIVED.json, scripts/ckpt_archive.py) must name a commit of this
history that holds each file it lists (skipped in a shallow clone).

Also fails when a results directory with a README.md has no PROVENANCE.json
(results/regression/ is the refactoring guard's record and is exempt).
Without git (an exported tree) or in a shallow clone the ancestry check is
skipped with a note.
"""
import json
import os
import re
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import table1_io  # noqa: E402


def git(repo, *args):
    return subprocess.run(["git", "-C", repo, *args], capture_output=True, text=True)


# Settings a run takes from its dataset or CNN, not from its command.
DATA_SIZED = {"policy.image_dim", "policy.master_question.vocab_size",
              "policy.pacman_question.vocab_size", "cnn.image_size"}


# Fields added to a settings table after some records were made, each with
# the value that computes what the code before it did: a record without the
# field matches today's only where today's resolves to that value.
ADDED = {"policy.sense_blocked": False, "held_out_train_houses": 0, "question_only": False}


def differences(recorded, today, prefix=""):
    """(field, recorded, today) for every leaf that differs."""
    if isinstance(recorded, dict) and isinstance(today, dict):
        out = []
        for k in sorted(set(recorded) | set(today)):
            f = f"{prefix}{k}"
            if f in DATA_SIZED:
                continue
            if k not in recorded and f in ADDED and today.get(k) == ADDED[f]:
                continue
            if k not in recorded or k not in today:
                out.append((f, recorded.get(k, "(absent)"), today.get(k, "(absent)")))
            else:
                out += differences(recorded[k], today[k], f + ".")
        return out
    return [] if recorded == today else [(prefix.rstrip("."), recorded, today)]


def check_stages(d, rel, stages, nmc, problems):
    """Each stage's recorded settings against today's for its command."""
    for st in stages:
        try:
            with open(os.path.join(d, st["record"])) as f:
                recorded = json.load(f)[st["field"]]
        except (OSError, ValueError, KeyError) as e:
            problems.append(f"{rel}: stage '{st.get('name')}': record {st.get('record')}: {e}")
            continue
        r = subprocess.run([nmc, *st["args"], "--print-config"], capture_output=True, text=True)
        if r.returncode != 0:
            problems.append(f"{rel}: stage '{st['name']}': nmc {' '.join(st['args'])} --print-config: "
                            f"{r.stderr.strip()}")
            continue
        for field, was, now in differences(recorded, json.loads(r.stdout)):
            problems.append(f"{rel}: stage '{st['name']}': field '{field}': recorded {json.dumps(was)}, "
                            f"today's code resolves {json.dumps(now)} for the same command "
                            f"(a changed default; regenerate the result or say why not)")


MACHINE_PATH = re.compile(r"(^|[\s\"'(=:])(/root/|/home/|/tmp/)")


def machine_paths(results):
    """Pages, logs and READMEs under results/ that name a path of the machine that made them."""
    out = []
    for dirpath, _, files in os.walk(results):
        for fn in files:
            if not fn.endswith((".md", ".txt", ".html")):
                continue
            p = os.path.join(dirpath, fn)
            with open(p, encoding="utf-8", errors="replace") as f:
                for n, line in enumerate(f, 1):
                    if MACHINE_PATH.search(line):
                        out.append(f"{os.path.relpath(p, os.path.dirname(results))}:{n}: names a machine path "
                                   f"({line.strip()[:80]}); write it relative to the study")
                        break
    return out


def main(argv):
    repo = os.path.abspath(argv[1] if len(argv) > 1 else os.path.join(os.path.dirname(__file__), ".."))
    nmc = argv[2] if len(argv) > 2 else os.environ.get("NMC", os.path.join(repo, "build/release/apps/nmc/nmc"))
    if not os.access(nmc, os.X_OK):
        print(f"check_results: no nmc binary at {nmc}; the stages' settings not checked")
        nmc = None
    stages_checked = 0
    results = os.path.join(repo, "results")
    have_git = git(repo, "rev-parse", "HEAD").returncode == 0
    if not have_git:
        print("check_results: not a git checkout; commit ancestry not checked")
    elif git(repo, "rev-parse", "--is-shallow-repository").stdout.strip() == "true":
        have_git = False  # a shallow clone lacks the older commits
        print("check_results: a shallow clone; commit ancestry not checked")
    dirs = []
    for name in sorted(os.listdir(results)):
        d = os.path.join(results, name)
        if not os.path.isdir(d) or name == "regression":
            continue
        dirs.append(d)
        dirs += [os.path.join(d, s) for s in sorted(os.listdir(d))
                 if os.path.isdir(os.path.join(d, s)) and
                 os.path.exists(os.path.join(d, s, "README.md"))]
    problems, checked = machine_paths(results), 0
    for d in dirs:
        rel = os.path.relpath(d, repo)
        prov = os.path.join(d, "PROVENANCE.json")
        if not os.path.exists(prov):
            if os.path.exists(os.path.join(d, "README.md")) or os.path.basename(os.path.dirname(d)) == "results":
                problems.append(f"{rel}: no PROVENANCE.json (commit, current)")
            continue
        try:
            with open(prov) as f:
                p = json.load(f)
            commit, current = p["commit"], p["current"]
        except (OSError, ValueError, KeyError) as e:
            problems.append(f"{rel}/PROVENANCE.json: needs \"commit\" and \"current\" ({e})")
            continue
        if not isinstance(current, bool):
            problems.append(f"{rel}/PROVENANCE.json: field 'current' must be true or false")
            continue
        checked += 1
        if p.get("stages") and nmc:
            check_stages(d, rel, p["stages"], nmc, problems)
            stages_checked += len(p["stages"])
        if have_git:
            if git(repo, "cat-file", "-e", f"{commit}^{{commit}}").returncode != 0:
                problems.append(f"{rel}/PROVENANCE.json: commit {commit} is not in this repository")
            elif git(repo, "merge-base", "--is-ancestor", commit, "HEAD").returncode != 0:
                problems.append(f"{rel}/PROVENANCE.json: commit {commit} is not an ancestor of HEAD")
        if not current:
            text = ""
            for doc in ("README.md", "summary.md"):
                if os.path.exists(os.path.join(d, doc)):
                    text += open(os.path.join(d, doc)).read()
            if not any(l.startswith("> Older than the code:") for l in text.splitlines()):
                problems.append(f"{rel}: PROVENANCE.json says it is not current, and README.md has no "
                                "'> Older than the code:' line (README.md or summary.md) saying why")
        rows = p.get("not_reproduced", [])
        if rows:
            text = open(os.path.join(d, "README.md")).read() if os.path.exists(os.path.join(d, "README.md")) else ""
            lines = [l for l in text.splitlines() if l.startswith("> Not reproduced:")]
            for row in rows:
                if not any(row in l for l in lines):
                    problems.append(f"{rel}: PROVENANCE.json lists '{row}' as not reproduced, and README.md "
                                    "has no '> Not reproduced:' line naming it")
    tables = archives = 0
    for root, _, names in os.walk(results):
        for n in sorted(names):
            path = os.path.join(root, n)
            rel = os.path.relpath(path, repo)
            if n.startswith("table1") and n.endswith(".json") or n == "pacman_table1.json":
                try:
                    table1_io.load(path)
                    tables += 1
                except (OSError, ValueError, KeyError) as e:
                    problems.append(f"{rel}: does not read with its episodes: {e}")
            elif n == "ARCHIVED.json" and have_git:
                r = subprocess.run([sys.executable, os.path.join(repo, "scripts", "ckpt_archive.py"), "check", root],
                                   capture_output=True, text=True, cwd=repo)
                archives += 1
                if r.returncode != 0:
                    problems.append(f"{rel}: {r.stderr.strip()}")
    for p in problems:
        print(f"check_results: {p}", file=sys.stderr)
    if problems:
        sys.exit(1)
    print(f"check_results: {checked} committed results, each from an ancestor of HEAD or saying why not; "
          f"{tables} tables read whole, {archives} checkpoint archives found in history, "
          f"{stages_checked} stages' settings equal to today's")


if __name__ == "__main__":
    main(sys.argv)
