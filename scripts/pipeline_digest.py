#!/usr/bin/env python3
"""Digests of a pipeline run's outputs, to prove that a refactoring changed
no result (docs/architecture.md, "Refactoring without changing outputs").

    scripts/pipeline_digest.py record DIR > RECORD.json
    scripts/pipeline_digest.py check RECORD.json DIR     exit 1 on a difference

What is digested, for every file under DIR:
  * checkpoints (*.ckpt, *.ckpt.last): their tensors' names and bytes (the
    header holds timings and is left out; scripts/crashcheck.py parses it);
  * JSON files: the document with every timing field removed (keys named
    seconds, *_seconds, *_s, *per_s, wall*, date*, machine, cpu, code*,
    binary*, and checkpoint checksums, fnv1a64) and the run's directory replaced by <run> in every string,
    dumped canonically;
  * everything else (PNG plots, HTML, text tables) is not compared: plots
    and pages embed timings and versions.
Table 1's episodes (eval/table1.json with its sidecar, read as one
document through table1_io.py; the sidecar is not digested on its own) and
every trace file are JSON, so they are compared exactly.
"""

import hashlib
import json
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import crashcheck  # noqa: E402  (the checkpoint parser)
import table1_io  # noqa: E402  (Table 1's summary and episodes sidecar)

# fnv1a64: a checkpoint file's checksum, which covers its header's timings
# (the tensors are compared through the checkpoint itself).
TIMING = re.compile(r"^(seconds|.*_seconds|.*_s|.*per_s|wall.*|date.*|machine|cpu.*|code.*|binary.*|fnv1a64)$")


def strip_timings(j, root):
    """`j` without timing fields, with the run's directory written <run>."""
    if isinstance(j, dict):
        return {k: strip_timings(v, root) for k, v in j.items() if not TIMING.match(k)}
    if isinstance(j, list):
        return [strip_timings(v, root) for v in j]
    if isinstance(j, str):
        return j.replace(root, "<run>")
    return j


def digest_file(path, root):
    """The digest of one file, or None if it is not compared."""
    name = os.path.basename(path)
    with open(path, "rb") as f:
        data = f.read()
    if name.endswith(".ckpt") or name.endswith(".ckpt.last"):
        return "tensors:" + crashcheck.tensor_digest(data)
    if name.endswith(".episodes.json.gz"):
        return None  # digested with its table
    if name.endswith(".json"):
        doc = json.loads(data)
        if isinstance(doc, dict) and table1_io.POINTER in doc:
            doc = table1_io.load(path)
        doc = strip_timings(doc, root)
        text = json.dumps(doc, sort_keys=True, separators=(",", ":"))
        return "json:" + hashlib.sha256(text.encode()).hexdigest()[:16]
    return None


def record(root):
    root = root.rstrip("/")
    out = {}
    for dirpath, dirnames, filenames in os.walk(root):
        dirnames.sort()
        # The report and rendered episodes are pictures and pages.
        dirnames[:] = [d for d in dirnames if d not in ("report", "episodes", "fig3")]
        for fn in sorted(filenames):
            p = os.path.join(dirpath, fn)
            d = digest_file(p, root)
            if d is not None:
                out[os.path.relpath(p, root)] = d
    return out


def main(argv):
    if len(argv) == 3 and argv[1] == "record":
        json.dump({"format": "nmc-pipeline-digest", "files": record(argv[2])}, sys.stdout,
                  indent=1, sort_keys=True)
        print()
        return 0
    if len(argv) == 4 and argv[1] == "check":
        with open(argv[2]) as f:
            want = json.load(f)["files"]
        got = record(argv[3])
        bad = 0
        for k in sorted(set(want) | set(got)):
            if want.get(k) != got.get(k):
                print(f"differs: {k}: recorded {want.get(k)}, now {got.get(k)}")
                bad += 1
        print(f"pipeline_digest: {len(want)} recorded files, {bad} differ")
        return 1 if bad else 0
    print(__doc__, file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv))
