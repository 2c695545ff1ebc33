#!/usr/bin/env python3
"""Checkpoints a results folder keeps in git history, not in the work tree.

A study's checkpoints (tens of MB) are inputs to nothing but a rerun; its
reports (*.ckpt.json), Table 1 and per-episode values stay in the work
tree. `archive` lists the checkpoints under DIR in DIR/ARCHIVED.json (the
commit that holds them, each file's size and sha256) and removes them from
the work tree (`git rm`); `restore` writes them back from that commit,
checked, for a script that goes on from them (scripts/beyond_carry.sh).

    scripts/ckpt_archive.py archive DIR          # files committed at HEAD
    scripts/ckpt_archive.py restore DIR [OUT]    # into OUT (default DIR)
    scripts/ckpt_archive.py check DIR            # the commit holds every file

A shallow clone lacks the commit: fetch the history (git fetch --unshallow).
"""
import hashlib
import json
import os
import subprocess
import sys

INDEX = "ARCHIVED.json"


def git(*args, data=False):
    r = subprocess.run(["git", *args], capture_output=True, check=False)
    if r.returncode != 0:
        raise RuntimeError(f"git {' '.join(args)}: {r.stderr.decode().strip()}")
    return r.stdout if data else r.stdout.decode().strip()


def repo_path(path):
    return os.path.relpath(os.path.abspath(path), git("rev-parse", "--show-toplevel"))


def archive(d):
    commit = git("rev-parse", "HEAD")
    files = {}
    for root, _, names in os.walk(d):
        for n in sorted(names):
            if not n.endswith(".ckpt"):
                continue
            p = os.path.join(root, n)
            blob = git("show", f"{commit}:{repo_path(p)}", data=True)
            if blob != open(p, "rb").read():
                raise RuntimeError(f"{p}: differs from HEAD: commit it first")
            files[os.path.relpath(p, d)] = {"bytes": len(blob), "sha256": hashlib.sha256(blob).hexdigest()}
    if not files:
        raise RuntimeError(f"{d}: no checkpoint to archive")
    index = os.path.join(d, INDEX)
    old = json.load(open(index)) if os.path.exists(index) else None
    doc = {"format": "nmc-ckpt-archive", "commit": commit, "dir": repo_path(d),
           "files": dict(sorted(files.items()))}
    if old:
        raise RuntimeError(f"{index}: exists: restore and remove it before archiving again")
    with open(index, "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
    git("rm", "-q", *[os.path.join(d, p) for p in files])
    print(f"ckpt_archive: {len(files)} checkpoints, {sum(v['bytes'] for v in files.values()) / 1e6:.1f} MB, "
          f"in {commit[:10]}")


def load_index(d):
    index = os.path.join(d, INDEX)
    doc = json.load(open(index))
    if doc.get("format") != "nmc-ckpt-archive" or not isinstance(doc.get("files"), dict):
        raise RuntimeError(f"{index}: not a checkpoint archive index")
    return doc


def blob_of(doc, rel):
    path = f"{doc['dir']}/{rel}"
    try:
        blob = git("show", f"{doc['commit']}:{path}", data=True)
    except RuntimeError as e:
        raise RuntimeError(f"{path}: not in commit {doc['commit'][:10]} (a shallow clone? "
                           f"git fetch --unshallow): {e}") from None
    want = doc["files"][rel]
    if len(blob) != want["bytes"] or hashlib.sha256(blob).hexdigest() != want["sha256"]:
        raise RuntimeError(f"{path}: commit {doc['commit'][:10]} holds other bytes than {INDEX} records")
    return blob


def restore(d, out):
    doc = load_index(d)
    for rel in doc["files"]:
        dst = os.path.join(out, rel)
        if os.path.exists(dst):
            continue
        blob = blob_of(doc, rel)
        os.makedirs(os.path.dirname(dst) or ".", exist_ok=True)
        tmp = f"{dst}.tmp.{os.getpid()}"
        with open(tmp, "wb") as f:
            f.write(blob)
        os.replace(tmp, dst)
    print(f"ckpt_archive: {len(doc['files'])} checkpoints of {d} in {out}")


def check(d):
    doc = load_index(d)
    for rel in doc["files"]:
        blob_of(doc, rel)
    print(f"ckpt_archive: {d}: {len(doc['files'])} checkpoints in {doc['commit'][:10]}")


def main(argv):
    try:
        if len(argv) == 3 and argv[1] == "archive":
            archive(argv[2])
        elif len(argv) in (3, 4) and argv[1] == "restore":
            restore(argv[2], argv[3] if len(argv) == 4 else argv[2])
        elif len(argv) == 3 and argv[1] == "check":
            check(argv[2])
        else:
            print(__doc__, file=sys.stderr)
            return 2
    except (OSError, RuntimeError, ValueError, KeyError) as e:
        print(f"ckpt_archive: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
