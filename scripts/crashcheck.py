#!/usr/bin/env python3
"""Checks a job's output directory after a kill (scripts/crashtest.sh):
every file under its final name must be whole and readable (JSON parses;
checkpoints and paths.bin have their magic and a matching FNV-1a trailer;
PNGs their signature); temporaries (*.tmp.<pid>) of killed writers are
listed apart. With --digest, prints one line per checkpoint: its tensors'
names and bytes hashed (the header, which holds timings, left out), so two
runs' weights can be compared.

    scripts/crashcheck.py DIR            exit 1 if a file is damaged
    scripts/crashcheck.py --digest DIR   print tensor digests
    scripts/crashcheck.py --max-diff A B the largest |a - b| over the tensors
                                         of the checkpoints in dirs A and B
"""

import hashlib
import json
import os
import re
import struct
import sys

FNV_OFFSET, FNV_PRIME = 1469598103934665603, 1099511628211


def fnv1a64(data):
    h = FNV_OFFSET
    for b in data:
        h = ((h ^ b) * FNV_PRIME) & 0xFFFFFFFFFFFFFFFF
    return h


def sealed(data, magic):
    """True iff `data` starts with `magic` and ends with the FNV-1a of the rest."""
    if len(data) < len(magic) + 8 or not data.startswith(magic):
        return False
    (stored,) = struct.unpack("<Q", data[-8:])
    return stored == fnv1a64(data[:-8])


def raw_tensors(data):
    """A checkpoint's tensors as (name bytes, dtype code, data bytes), in
    file order, skipping the header."""
    pos = 12
    (header_len,) = struct.unpack_from("<Q", data, pos)
    pos += 8 + header_len
    (count,) = struct.unpack_from("<I", data, pos)
    pos += 4
    for _ in range(count):
        (name_len,) = struct.unpack_from("<I", data, pos)
        name = data[pos + 4:pos + 4 + name_len]
        pos += 4 + name_len
        dtype = data[pos]
        (rank,) = struct.unpack_from("<I", data, pos + 1)
        pos += 5 + 8 * rank
        (n,) = struct.unpack_from("<Q", data, pos)
        pos += 8
        yield name, dtype, data[pos:pos + n]
        pos += n


def tensor_digest(data):
    """Hash of a checkpoint's tensors (names and bytes), skipping the header."""
    h = hashlib.sha256()
    for name, _, raw in raw_tensors(data):
        h.update(name)
        h.update(raw)
    return h.hexdigest()[:16]


def tensors(data):
    """A checkpoint's tensors as {name: array of numbers} (the standard
    library's array: no NumPy needed)."""
    import array  # noqa: PLC0415 - only --max-diff needs it

    codes = ["f", "d", "q", "i", "B"]  # the checkpoint's dtype codes, in order
    out = {}
    for name, dtype, raw in raw_tensors(data):
        a = array.array(codes[dtype])
        a.frombytes(raw)  # little-endian, as the writer's x86-64 / arm64
        out[name.decode()] = a
    return out


def max_diff(a_dir, b_dir):
    worst = 0.0
    for f in sorted(os.listdir(a_dir)):
        if not (f.endswith(".ckpt") or f.endswith(".ckpt.last")):
            continue
        with open(os.path.join(a_dir, f), "rb") as fa, open(os.path.join(b_dir, f), "rb") as fb:
            ta, tb = tensors(fa.read()), tensors(fb.read())
        if ta.keys() != tb.keys() or any(len(ta[k]) != len(tb[k]) for k in ta):
            return float("inf")
        for k in ta:
            if len(ta[k]):
                worst = max(worst, max(abs(x - y) for x, y in zip(ta[k], tb[k])))
    return worst


def check(path):
    """None if the file is whole, else what is wrong with it."""
    with open(path, "rb") as f:
        data = f.read()
    name = os.path.basename(path)
    if name.endswith(".json"):
        try:
            json.loads(data)
        except ValueError as e:
            return f"not valid JSON: {e}"
    elif name.endswith(".ckpt") or name.endswith(".ckpt.last"):
        if not sealed(data, b"NMCCKPT1"):
            return "checkpoint magic or checksum wrong"
    elif name == "paths.bin":
        if not sealed(data, b"NMCPATHS"):
            return "paths.bin magic or checksum wrong"
    elif name.endswith(".png"):
        if not data.startswith(b"\x89PNG\r\n\x1a\n"):
            return "not a PNG"
    return None


def main():
    args = sys.argv[1:]
    if args and args[0] == "--max-diff" and len(args) == 3:
        print(f"{max_diff(args[1], args[2]):.3g}")
        return 0
    digest = args and args[0] == "--digest"
    if digest:
        args = args[1:]
    if len(args) != 1:
        print(__doc__, file=sys.stderr)
        return 2
    bad, temporaries, checked = [], [], 0
    for dirpath, _, files in os.walk(args[0]):
        for f in sorted(files):
            path = os.path.join(dirpath, f)
            if re.search(r"\.tmp\.\d+$", f):
                temporaries.append(path)
                continue
            if digest:
                if f.endswith(".ckpt") or f.endswith(".ckpt.last"):
                    with open(path, "rb") as fh:
                        print(os.path.relpath(path, args[0]), tensor_digest(fh.read()))
                continue
            problem = check(path)
            checked += 1
            if problem:
                bad.append(f"{path}: {problem}")
    if digest:
        return 0
    for b in bad:
        print("damaged:", b)
    print(json.dumps({"checked": checked, "damaged": len(bad), "temporaries": len(temporaries)}))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
