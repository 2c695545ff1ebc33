#!/usr/bin/env python3
"""Table 1 files for the scripts: the Python side of src/nmc/task/table1.h.

`nmc eval eqa` writes DIR/table1.json (the rows' summaries and intervals)
and DIR/table1.episodes.json.gz (each row's per-episode columns, gzip);
table1.json's "episodes_file" names the sidecar with its size and checksum.
In memory a table is one dict with each T-k column's "episodes" in place.

    import table1_io; t = table1_io.load(path)    # episodes merged in
    table1_io.save(path, t)                        # the two files again
    scripts/table1_io.py split TABLE1_JSON         # an inline table -> the two files
    scripts/table1_io.py check TABLE1_JSON         # loads, or exits 1 naming the fault
    scripts/table1_io.py copy SRC_JSON DST_JSON    # both files (DST's folder is made)

A table written before the sidecar (episodes inline) loads as it is.
"""
import copy
import gzip
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from crashcheck import fnv1a64 as fnv  # noqa: E402  (nmc's Fnv1a64, core/binary_io.cc)

FORMAT = "nmc-table1-episodes"
POINTER = "episodes_file"


class TableError(ValueError):
    """A table or sidecar that cannot be read; the message names the file."""


def episodes_path(table_path):
    stem = table_path[:-5] if table_path.endswith(".json") else table_path
    return stem + ".episodes.json.gz"


def _columns(row):
    return [k for k, v in row.items() if k.startswith("T-") and isinstance(v, dict)]


def load(path):
    """The table at `path` with its episodes merged in (TableError if not)."""
    with open(path) as f:
        try:
            t = json.load(f)
        except json.JSONDecodeError as e:
            raise TableError(f"{path}: not JSON ({e})") from None
    if not isinstance(t, dict) or not isinstance(t.get("rows", {}), dict):
        raise TableError(f"{path}: expected a Table 1 object with a \"rows\" object")
    ref = t.pop(POINTER, None)
    if ref is None:
        return t
    side = os.path.join(os.path.dirname(path), ref["path"])
    if not os.path.exists(side):
        raise TableError(f"{side}: not found: {path} keeps its per-episode values there")
    data = open(side, "rb").read()
    if len(data) != ref["bytes"] or "%016x" % fnv(data) != ref["fnv1a64"]:
        raise TableError(f"{side}: is not the file {path} recorded (size or checksum differs)")
    doc = json.loads(gzip.decompress(data))
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise TableError(f"{side}: expected \"format\": \"{FORMAT}\"")
    for label, cols in doc["rows"].items():
        if label not in t["rows"]:
            raise TableError(f"{side}: rows.{label}: is not a row of {path}")
        for k, e in cols.items():
            if not isinstance(t["rows"][label].get(k), dict):
                raise TableError(f"{side}: rows.{label}.{k}: is not a column of {path}")
            t["rows"][label][k]["episodes"] = e
    return t


def summary(table):
    """`table` without any column's episodes (a copy)."""
    t = copy.deepcopy(table)
    for row in t.get("rows", {}).values():
        for k in _columns(row):
            row[k].pop("episodes", None)
    return t


def _write(path, data):
    tmp = f"{path}.tmp.{os.getpid()}"
    with open(tmp, "wb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def save(path, table):
    """Writes `table` as the summary and its sidecar, the sidecar first."""
    episodes = {}
    for label, row in table.get("rows", {}).items():
        for k in _columns(row):
            if "episodes" in row[k]:
                episodes.setdefault(label, {})[k] = row[k]["episodes"]
    s = summary(table)
    s.pop(POINTER, None)
    side = episodes_path(path)
    if episodes:
        text = json.dumps({"format": FORMAT, "rows": episodes}, separators=(",", ":")) + "\n"
        data = gzip.compress(text.encode(), compresslevel=9, mtime=0)
        _write(side, data)
        s[POINTER] = {"path": os.path.basename(side), "fnv1a64": "%016x" % fnv(data),
                      "bytes": len(data)}
    elif os.path.exists(side):
        os.remove(side)
    _write(path, (json.dumps(s, indent=1) + "\n").encode())


def main(argv):
    if not ((len(argv) == 3 and argv[1] in ("split", "check")) or (len(argv) == 4 and argv[1] == "copy")):
        print(__doc__, file=sys.stderr)
        return 2
    try:
        t = load(argv[2])
        if argv[1] == "copy":
            os.makedirs(os.path.dirname(os.path.abspath(argv[3])), exist_ok=True)
            save(argv[3], t)
        elif argv[1] == "split":
            save(argv[2], t)
            if load(argv[2]) != t:
                raise TableError(f"{argv[2]}: the written table does not read back equal")
    except (OSError, TableError, KeyError, ValueError) as e:
        print(f"table1_io: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
