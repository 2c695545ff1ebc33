#!/usr/bin/env bash
# The shipped models on houses they never saw (ctest: cli.shipped): a tiny
# dataset from generator seeds far from every preset's, with its own smaller
# vocabulary, evaluated with `nmc eval eqa --models`; and the ceiling table
# (scripts/ceiling.sh) on it, whose expert master on ideal sub-policies must
# end nearly every episode in the target's room; and docs/mission.md's
# `nmc ask` examples on the default house.
#   apps/nmc/cli_shipped_test.sh path/to/nmc SOURCE_DIR
set -uo pipefail
nmc="$1"
src="$2"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0
. "$(dirname "$0")/cli_test_lib.sh"
export OMP_WAIT_POLICY=PASSIVE

"$nmc" data build --preset tiny --set first_seed=7770001 test_houses=2 --out "$tmp/data" > /dev/null 2>&1 ||
  { echo "FAIL: data build"; exit 1; }
if ! out=$("$nmc" eval eqa --data "$tmp/data" --models "$src/models" --model nmc --model pacman \
             --split test --out "$tmp/eval" 2>&1); then
  echo "FAIL: eval eqa --models on unseen houses: $(tail -c 400 <<<"$out")"; fails=$((fails + 1))
fi
python3 - "$tmp/eval/table1.json" "$src/scripts" <<'PY' || fails=$((fails + 1))
import sys
sys.path.insert(0, sys.argv[2])
import table1_io
rows = table1_io.load(sys.argv[1])["rows"]  # the summary with its episodes sidecar
assert set(rows) == {"nmc", "pacman"}, f"FAIL: rows {sorted(rows)}"
for name, r in rows.items():
    assert r["T-10"]["count"] > 0, f"FAIL: {name} ran no T-10 episode"
    assert len(r["T-10"]["episodes"]["question"]) == r["T-10"]["count"], f"FAIL: {name}: episodes"
PY

# A question with a word the models do not know is refused, naming the word.
cp -r "$tmp/data" "$tmp/data_word"
python3 - "$tmp/data_word" "$src/scripts" <<'PY'
import json, os, sys
d = sys.argv[1]
sys.path.insert(0, sys.argv[2])
from slim_checkpoint import fnv  # nmc's checksum
q = json.load(open(os.path.join(d, "questions.json")))
for house in q["houses"].values():
    for e in house:
        e["question"] = "wot " + e["question"]
data = (json.dumps(q, indent=1) + "\n").encode()
open(os.path.join(d, "questions.json"), "wb").write(data)
meta = json.load(open(os.path.join(d, "dataset.json")))
meta["checksums"]["questions.json"] = "%016x" % fnv(data)
json.dump(meta, open(os.path.join(d, "dataset.json"), "w"))
PY
expect_error "wot" eval eqa --data "$tmp/data_word" --models "$src/models" --model nmc --split train --out "$tmp/eval_word"

SPLIT=test NMC="$nmc" bash "$src/scripts/ceiling.sh" "$tmp/data" "$tmp/ceiling" "$src/models" > "$tmp/ceiling.log" 2>&1 ||
  { echo "FAIL: scripts/ceiling.sh: $(tail -c 400 "$tmp/ceiling.log")"; fails=$((fails + 1)); }
python3 - "$tmp/ceiling/table1.json" "$tmp/ceiling/ceiling.md" <<'PY' || fails=$((fails + 1))
import json, sys
rows = json.load(open(sys.argv[1]))["rows"]
assert len(rows) == 5, f"FAIL: ceiling rows {sorted(rows)}"
best = rows["expert master [map], ideal sub-policies [map]"]
for k in ("T-10", "T-30", "T-50"):
    assert best[k]["r_T"] >= 75, f"FAIL: expert master on ideal sub-policies: %r_T {best[k]['r_T']} at {k}"
assert rows["NMC (BC+A3C), 300 actions"]["executor"]["max_actions"] == 300
md = open(sys.argv[2]).read()
assert "answers inside it" in md and "expert master [map]" in md, "FAIL: ceiling.md"
PY
# docs/mission.md's `nmc ask` examples, run as written on the default house
# (900001) with the shipped models: "read as" and "refused" comments are
# what the command must do.
python3 - "$nmc" "$src/models" "$src/docs/mission.md" "$tmp/ask" <<'PY' || fails=$((fails + 1))
import re, shlex, subprocess, sys
nmc, models, doc, out = sys.argv[1:]
examples = [l for l in open(doc).read().splitlines() if l.startswith('$nmc ask "')]
assert len(examples) >= 5, f"FAIL: {len(examples)} ask examples in {doc}"
bad = 0
for line in examples:
    cmd, _, comment = line.partition("#")
    args = shlex.split(cmd)[1:]
    args = [out if a == "out/ask" else a for a in args]
    r = subprocess.run([nmc] + args + ["--models", models], capture_output=True, text=True, timeout=300)
    text = r.stdout + r.stderr
    want = re.search(r'read as "([^"]+)"', comment)
    first = re.search(r'"([^"]+)" first', comment)
    ok = (r.returncode == 2 and "nearest supported phrasings" in text) if "refused" in comment else r.returncode == 0
    if ok and want:
        ok = f"Q1: {want.group(1)}" in text
    if ok and first:
        ok = f'phrasings: "{first.group(1)}"' in text
    if not ok:
        bad += 1
        print(f"FAIL: {line.strip()} (exit {r.returncode}): {text[-300:]}")
sys.exit(1 if bad else 0)
PY

if [ "$fails" -gt 0 ]; then
  echo "$fails check(s) failed"
  exit 1
fi
echo "all shipped-model checks passed"
