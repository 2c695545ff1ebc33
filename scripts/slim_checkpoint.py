#!/usr/bin/env python3
"""A checkpoint small enough to keep in git: the same model, kind, config
and training state, without the optimizer blob and without the state
fields named (default: "paths", the labelled states a DAgger run keeps for
resuming). It loads wherever the original does as an input or a warm start
(eval, --init, --subpolicies), not to resume the run:

    scripts/slim_checkpoint.py IN OUT [FIELD ...]

The format is nmc's (src/nmc/nn/checkpoint.h):
  "NMCCKPT1" | u32 version | u64 header bytes | header JSON | u32 tensor
  count | tensors... | u64 blob bytes, blob | u64 checksum of all before
(nmc's HexChecksum: FNV-1a 64 with its own offset basis, core/binary_io.cc).
OUT is written whole or not at all."""
import json
import os
import struct
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from crashcheck import fnv1a64 as fnv  # noqa: E402  (nmc's Fnv1a64)

MAGIC = b"NMCCKPT1"


def main(argv):
    if len(argv) < 3:
        sys.exit("usage: scripts/slim_checkpoint.py IN OUT [FIELD ...]")
    src, dst, fields = argv[1], argv[2], argv[3:] or ["paths"]
    if os.path.abspath(src) == os.path.abspath(dst):
        sys.exit(f"slim_checkpoint: OUT is IN ({src})")
    data = open(src, "rb").read()
    if data[:8] != MAGIC:
        sys.exit(f"slim_checkpoint: {src}: not an nmc checkpoint")
    (stored,) = struct.unpack_from("<Q", data, len(data) - 8)
    if stored != fnv(data[:-8]):
        sys.exit(f"slim_checkpoint: {src}: checksum: damaged or truncated")
    (hlen,) = struct.unpack_from("<Q", data, 12)
    header = json.loads(data[20:20 + hlen])
    for f in fields:
        header["state"].pop(f, None)
    tensors_at = 20 + hlen
    pos = tensors_at  # walk the tensors to the blob
    (count,) = struct.unpack_from("<I", data, pos)
    pos += 4
    for _ in range(count):
        (nlen,) = struct.unpack_from("<I", data, pos)
        pos += 4 + nlen + 1
        (rank,) = struct.unpack_from("<I", data, pos)
        pos += 4 + 8 * rank
        (nbytes,) = struct.unpack_from("<Q", data, pos)
        pos += 8 + nbytes
    tensors = data[tensors_at:pos]
    (blob_len,) = struct.unpack_from("<Q", data, pos)
    if pos + 8 + blob_len != len(data) - 8:
        sys.exit(f"slim_checkpoint: {src}: unexpected layout")
    h = json.dumps(header, separators=(",", ":")).encode()
    out = MAGIC + data[8:12] + struct.pack("<Q", len(h)) + h + tensors + struct.pack("<Q", 0)
    out += struct.pack("<Q", fnv(out))
    with open(dst + ".partial", "wb") as f:
        f.write(out)
    os.replace(dst + ".partial", dst)
    print(f"slim_checkpoint: {dst}: {len(out) / 1e6:.1f} MB (from {len(data) / 1e6:.1f} MB)")


if __name__ == "__main__":
    main(sys.argv)
