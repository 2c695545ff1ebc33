#!/usr/bin/env bash
# The whole pipeline on one preset, from nothing to Table 1:
#   scripts/pipeline.sh [tiny|small|paper] [OUT]      (default: small out/small)
# dataset -> multitask CNN -> VQA -> behaviour cloning of the NMC master,
# the sub-policies and PACMAN -> sub-policy, master and full EQA evaluation
# (NMC, PACMAN, random, oracle) -> a rendered episode of each agent.
# Training lengths can be shortened for a smoke run:
#   CNN_STEPS=50 VQA_EPOCHS=5 BC_EPOCHS=2 scripts/pipeline.sh tiny out/tiny
# Every step resumes: a finished step is skipped or returns at once, and a
# killed training run continues from its last checkpoint.
set -euo pipefail

cd "$(dirname "$0")/.."
preset="${1:-small}"
out="${2:-out/$preset}"
nmc=./build/release/apps/nmc/nmc
[ -x "$nmc" ] || { echo "pipeline: build first (scripts/bootstrap.sh build)" >&2; exit 2; }
mkdir -p "$out"
step() { echo; echo "=== pipeline: $* ==="; }
t0=$(date +%s)
cnn_steps="${CNN_STEPS:-3000}"
vqa_epochs="${VQA_EPOCHS:-200}"
bc_sets=()
[ -z "${BC_EPOCHS:-}" ] || bc_sets=(--set "epochs=$BC_EPOCHS")

data="$out/data"
if [ -f "$data/dataset.json" ]; then
  step "dataset ($data exists)"
else
  step "dataset ($preset)"
  rm -rf "$data"
  $nmc data build --preset "$preset" --out "$data"
fi
$nmc data stats "$data" > "$out/stats.txt"

step "multitask CNN"
$nmc train cnn --data "$data" --out "$out/cnn.ckpt" --set "steps=$cnn_steps"
step "VQA"
$nmc train vqa --data "$data" --cnn "$out/cnn.ckpt" --out "$out/vqa.ckpt" --set "epochs=$vqa_epochs"
$nmc eval vqa --data "$data" --cnn "$out/cnn.ckpt" --checkpoint "$out/vqa.ckpt" \
  --json "$out/vqa_eval.json" > "$out/vqa_eval.txt"

for model in master subpolicies pacman; do
  step "behaviour cloning: $model"
  $nmc train bc --data "$data" --cnn "$out/cnn.ckpt" --model "$model" --out "$out/$model.ckpt" \
    ${bc_sets[@]+"${bc_sets[@]}"}
done

step "evaluation"
mkdir -p "$out/eval"
common=(--data "$data" --cnn "$out/cnn.ckpt")
$nmc eval subpolicies "${common[@]}" --subpolicies "$out/subpolicies.ckpt" \
  --out "$out/eval_subpolicies.json"
$nmc eval master "${common[@]}" --master "$out/master.ckpt"
$nmc eval eqa "${common[@]}" --vqa "$out/vqa.ckpt" --master "$out/master.ckpt" \
  --subpolicies "$out/subpolicies.ckpt" --pacman "$out/pacman.ckpt" \
  --model nmc pacman random oracle --out "$out/eval" | tee "$out/eval/table1.txt"

step "episodes"
for model in nmc pacman; do
  # The first T-30 episode of the test split.
  $nmc episode render --traces "$out/eval/traces_$model.json" --data "$data" --index 1 \
    --out "$out/episodes/$model"
done
echo
echo "pipeline: done in $(( $(date +%s) - t0 )) s; Table 1: $out/eval/table1.json"
