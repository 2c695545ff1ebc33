#!/usr/bin/env bash
# The model ablations on the small preset, each
# against a baseline trained by the same binary, seed and lengths:
#   scripts/ablation.sh [SMALL] [OUT]     (default: out/small out/abl)
# SMALL is a finished `scripts/pipeline.sh small` directory (its dataset
# and CNN are reused). Measured:
#   - EQA's question transforms in the VQA (question_transforms=true)
#   - dropout 0.5 on the policies' image layers (policy.image_dropout=0.5):
#     sub-policy BC success, the master's BC and IoUs, PACMAN BC and its
#     Table 1 row
#   - PACMAN's question transform (policy.pacman_question_transform=true)
#   - EQA's CNN decoder (cnn.decoder=eqa): CNN metrics, VQA, sub-policy BC
#   - 128x128 frames: a second dataset with agent.image_size=128 (same
#     houses, questions and paths), CNN, VQA, sub-policy BC
#   - the per-frame cost at 64 and 128 (nmc bench features / rl)
# then scripts/ablation_summary.py OUT > OUT/summary.md. Each step resumes
# or returns at once when done; times go to OUT/times.jsonl.
set -uo pipefail
cd "$(dirname "$0")/.."
small="${1:-out/small}"
o="${2:-out/abl}"
n="${NMC:-./build/release/apps/nmc/nmc}"
[ -f "$small/cnn.ckpt" ] && [ -f "$small/vqa.ckpt" ] || {
  echo "ablation: $small has no cnn.ckpt / vqa.ckpt (run scripts/pipeline.sh small first)" >&2; exit 2; }
mkdir -p "$o"
export OMP_WAIT_POLICY=PASSIVE
d="$small/data"
d128="$o/data128"
cnn="$small/cnn.ckpt"
failed=0
t() {  # t NAME COMMAND...: runs it, appends its wall time to times.jsonl
  local name=$1; shift
  local s; s=$(date +%s.%N)
  echo "=== ablation: $name" >&2
  "$@"; local rc=$?
  [ $rc -eq 0 ] || failed=1
  echo "{\"step\":\"$name\",\"seconds\":$(echo "$(date +%s.%N) - $s" | bc),\"rc\":$rc}" >> "$o/times.jsonl"
}
eqa_pacman() {  # eqa_pacman NAME CKPT: PACMAN's Table 1 row with the baseline VQA
  t "eqa_$1" "$n" eval eqa --data "$d" --cnn "$cnn" --vqa "$small/vqa.ckpt" --out "$o/eqa_$1" \
    --pacman "$2" --model pacman --label "PACMAN (BC) $1"
}
sub() {  # sub NAME DATA CNN [SET...]: sub-policy BC and its success on val
  local name=$1 data=$2 c=$3; shift 3
  t "bc_sub_$name" "$n" train bc --data "$data" --cnn "$c" --model subpolicies --out "$o/sub_$name.ckpt" "$@"
  t "eval_sub_$name" "$n" eval subpolicies --data "$data" --cnn "$c" --subpolicies "$o/sub_$name.ckpt" \
    --out "$o/eval_sub_$name.json"
}
vqa() {  # vqa NAME DATA CNN [SET...]
  local name=$1 data=$2 c=$3; shift 3
  t "vqa_$name" "$n" train vqa --data "$data" --cnn "$c" --out "$o/vqa_$name.ckpt" --set epochs=200 "$@"
  t "vqa_${name}_eval" "$n" eval vqa --data "$data" --cnn "$c" --checkpoint "$o/vqa_$name.ckpt" \
    --json "$o/vqa_${name}_eval.json"
}

# Baselines (the pipeline's settings) with this binary; the CNN is SMALL's.
cp "$small/cnn.ckpt.json" "$o/cnn_base.ckpt.json"
vqa base "$d" "$cnn"
sub base "$d" "$cnn"
t bc_pac_base "$n" train bc --data "$d" --cnn "$cnn" --model pacman --out "$o/pac_base.ckpt"
eqa_pacman base "$o/pac_base.ckpt"
# Item 1: EQA's transforms and dropout.
vqa qtr "$d" "$cnn" question_transforms=true
sub drop "$d" "$cnn" --set policy.image_dropout=0.5
for v in drop:policy.image_dropout=0.5 qtr:policy.pacman_question_transform=true; do
  t "bc_pac_${v%%:*}" "$n" train bc --data "$d" --cnn "$cnn" --model pacman --out "$o/pac_${v%%:*}.ckpt" --set "${v#*:}"
  eqa_pacman "${v%%:*}" "$o/pac_${v%%:*}.ckpt"
done
# The master with and without image dropout: BC loss, teacher-forced and
# free-running IoU (nmc eval master).
for v in base drop:policy.image_dropout=0.5; do
  name=${v%%:*} set=${v#*:}
  [ "$set" != "$v" ] || set=""
  t "bc_master_$name" "$n" train bc --data "$d" --cnn "$cnn" --model master --out "$o/master_$name.ckpt" \
    ${set:+--set "$set"}
  t "eval_master_$name" "$n" eval master --data "$d" --cnn "$cnn" --master "$o/master_$name.ckpt"
done
# PACMAN's rows in one table, and each variant paired against the baseline.
python3 - "$o" <<'PY'
import sys
sys.path.insert(0, "scripts")
import table1_io
o = sys.argv[1]
table = None
for k in ("base", "drop", "qtr"):
    t = table1_io.load(f"{o}/eqa_{k}/table1.json")
    if table is None:
        table = t
    else:
        table["rows"].update(t["rows"])
table1_io.save(f"{o}/pacman_table1.json", table)
PY
for v in drop qtr; do
  t "compare_$v" "$n" eval compare --table "$o/pacman_table1.json" --a "PACMAN (BC) $v" \
    --b "PACMAN (BC) base" --json "$o/compare_$v.json"
done
# Item 1: EQA's CNN decoder at 64.
t cnn_eqa "$n" train cnn --data "$d" --out "$o/cnn_eqa.ckpt" --set steps=3000 cnn.decoder=eqa
vqa cnn_eqa "$d" "$o/cnn_eqa.ckpt"
sub cnn_eqa "$d" "$o/cnn_eqa.ckpt"
# Item 4: 128x128 frames. The CNN gets 1,600 steps, not the pipeline's
# 3,000 (about 2 s a step on two cores, against about 0.3 s at 64), and a
# 64 CNN of the same 1,600 steps is its twin.
[ -f "$d128/dataset.json" ] ||
  t data128 "$n" data build --preset small --set agent.image_size=128 --out "$d128"
t cnn_128 "$n" train cnn --data "$d128" --out "$o/cnn_128.ckpt" --set steps=1600
vqa 128 "$d128" "$o/cnn_128.ckpt"
sub 128 "$d128" "$o/cnn_128.ckpt"
t cnn_64s1600 "$n" train cnn --data "$d" --out "$o/cnn_64s1600.ckpt" --set steps=1600
vqa 64s1600 "$d" "$o/cnn_64s1600.ckpt"
sub 64s1600 "$d" "$o/cnn_64s1600.ckpt"
# Costs, one after the other on an otherwise idle machine: CNN training
# steps (fresh, no evaluation), the feature pipeline, sub-policy RL.
mkdir -p "$o/cost"
for v in base:"$d"::150 eqa:"$d":cnn.decoder=eqa:150 128:"$d128"::60; do
  IFS=: read -r name data set steps <<< "$v"
  s=$(date +%s.%N)
  "$n" train cnn --data "$data" --out "$o/cost/cnn_$name.ckpt" --fresh --set "steps=$steps" \
    eval_every=100000 eval_batches=1 checkpoint_every=100000 $set > /dev/null 2>&1 || failed=1
  echo "{\"step\":\"cnn_cost_$name\",\"cnn_steps\":$steps,\"seconds\":$(echo "$(date +%s.%N) - $s" | bc)}" >> "$o/times.jsonl"
done
"$n" bench features --data "$d" --cnn "$cnn" > "$o/bench_features_64.json"
"$n" bench features --data "$d128" --cnn "$o/cnn_128.ckpt" > "$o/bench_features_128.json"
"$n" bench rl --data "$d" --cnn "$cnn" --init "$o/sub_base.ckpt" --set task=2 > "$o/bench_rl_64.json"
"$n" bench rl --data "$d128" --cnn "$o/cnn_128.ckpt" --init "$o/sub_128.ckpt" --set task=2 > "$o/bench_rl_128.json"
python3 scripts/ablation_summary.py "$o" "$small" > "$o/summary.md"
echo "ablation: $o/summary.md" >&2
exit $failed
