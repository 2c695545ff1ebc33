#!/usr/bin/env bash
# A study folder (the layout scripts/pipeline.sh writes) rebuilt from shipped
# models, so that work on top of a study (scripts/beyond.sh) needs neither
# the study's cache nor hours of training again:
#   scripts/study_from_models.sh OUT [MODELS] [TABLE1]
# (default MODELS: models/, TABLE1: results/<preset>/eval/table1.json)
# 1. the dataset, built again from the manifest's preset (the generator is
#    deterministic) and refused unless its checksum is the manifest's;
# 2. every shipped checkpoint copied to the name the study gave it (the
#    manifest's "from": master.ckpt, rl/master.ckpt, ...), its checksum
#    checked against the manifest's first;
# 3. the study's Table 1 (TABLE1) as OUT/eval/table1.json, so that new rows
#    join the study's own, and the RL runs' reports (rl/*.ckpt.json) from
#    the results folder that holds TABLE1, where it has them.
# The shipped checkpoints carry no optimizer state (nmc models ship): they
# serve as inputs and warm starts, not to resume the study's own runs.
# Resumes: a finished dataset and files already in place are kept.
set -euo pipefail

cd "$(dirname "$0")/.."
out="${1:?usage: scripts/study_from_models.sh OUT [MODELS] [TABLE1]}"
models="${2:-models}"
nmc="${NMC:-./build/release/apps/nmc/nmc}"
[ -x "$nmc" ] || { echo "study_from_models: build first (scripts/bootstrap.sh build)" >&2; exit 2; }
manifest="$models/manifest.json"
[ -f "$manifest" ] || { echo "study_from_models: $manifest is missing" >&2; exit 2; }
field() { python3 -c 'import json,sys; m=json.load(open(sys.argv[1])); print(eval("m" + sys.argv[2]))' "$manifest" "$1"; }
preset=$(field '["dataset"]["preset"]')
want=$(field '["dataset_checksum"]')
table1="${3:-results/$preset/eval/table1.json}"
[ -f "$table1" ] || { echo "study_from_models: $table1 is missing" >&2; exit 2; }
mkdir -p "$out/eval"

if [ ! -f "$out/data/dataset.json" ]; then
  rm -rf "$out/data.partial"
  "$nmc" data build --preset "$preset" --out "$out/data.partial"
  mv "$out/data.partial" "$out/data"
fi
got=$(python3 -c 'import sys; sys.path.insert(0, "scripts"); from slim_checkpoint import fnv
print("%016x" % fnv(open(sys.argv[1], "rb").read()))' "$out/data/dataset.json")  # nmc's HexChecksum
if [ "$got" != "$want" ]; then
  echo "study_from_models: $out/data/dataset.json has checksum $got, the models were trained on $want" \
       "($manifest dataset_checksum): the dataset code has changed since they were shipped" >&2
  exit 2
fi
echo "study_from_models: dataset $out/data ($preset, checksum $got)"

python3 - "$manifest" "$models" "$out" "$(dirname "$table1")/.." <<'EOF'
import json, os, shutil, sys
sys.path.insert(0, "scripts")
from slim_checkpoint import fnv as fnv_bytes  # nmc's HexChecksum
manifest, models, out, results = sys.argv[1:]
m = json.load(open(manifest))
def fnv(path):
    return f"{fnv_bytes(open(path, 'rb').read()):016x}"
for role, e in sorted(m["models"].items()):
    src, dst = os.path.join(models, e["file"]), os.path.join(out, e["from"])
    if os.path.exists(dst) and fnv(dst) == e["fnv1a64"]:
        continue
    if fnv(src) != e["fnv1a64"]:
        sys.exit(f"study_from_models: {src} does not match {manifest} models.{role}.fnv1a64")
    os.makedirs(os.path.dirname(dst) or ".", exist_ok=True)
    shutil.copyfile(src, dst + ".partial")
    os.replace(dst + ".partial", dst)
    print(f"study_from_models: {role}: {src} -> {dst}")
# Each RL run's report (its settings and budget: scripts/beyond.py reads
# them) from the study's committed results, where they are.
for role, e in sorted(m["models"].items()):
    report = os.path.join(results, e["from"] + ".json")
    dst = os.path.join(out, e["from"] + ".json")
    if e["from"].startswith("rl/") and os.path.isfile(report) and not os.path.exists(dst):
        shutil.copyfile(report, dst + ".partial")
        os.replace(dst + ".partial", dst)
EOF
# Rows written before tables recorded their dataset and split get the
# manifest's dataset checksum (models ship read it from the study's
# dataset.json, which the rebuilt one matches) and the table's split, so
# that `nmc eval eqa` adds rows to it.
python3 - "$table1" "$want" "$out/eval/table1.json" <<'EOF'
import sys
sys.path.insert(0, "scripts")
import table1_io
src, dataset, dst = sys.argv[1:]
t = table1_io.load(src)
for row in t["rows"].values():
    row.setdefault("dataset", dataset)
    row.setdefault("split", t["split"])
    if row["dataset"] != dataset:
        sys.exit(f"study_from_models: {src}: a row from dataset {row['dataset']}, not the models' {dataset}")
table1_io.save(dst, t)  # each file atomically, the sidecar first
EOF
echo "study_from_models: $out is the study of $(field '["code"]') (Table 1 from $table1)"
