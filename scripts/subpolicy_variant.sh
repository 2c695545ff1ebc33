#!/usr/bin/env bash
# The sub-policies of a study trained again with other BC settings, at the
# pipeline's budget, so that a change of their inputs or sizes is compared
# with the study's own runs seed by seed:
#   scripts/subpolicy_variant.sh STUDY OUT SET...
#   e.g. scripts/subpolicy_variant.sh out/small out/small/sense_blocked policy.sense_blocked=true
# STUDY is a study folder (scripts/pipeline.sh's: data/, cnn.ckpt, rl/);
# OUT gets subpolicies.ckpt (behaviour cloning with SET), the RL runs the
# pipeline makes from BC (rl/sub_<task>_bc_s<seed>.ckpt: seed 1 chains the
# tasks, the others start from BC; RL_STEPS env steps each, SUB_RL_SEEDS
# seeds; no runs from scratch), eval_subpolicies{,_rl}.json (from the
# expert's step on val, BC and the chained seed 1), eval/ (NMC on test
# with the study's RL master over the chained seed 1, for its traces) and
# compare.md: each run's validation success beside the study's run of the
# same task and seed, and how often the agent gets stuck
# (scripts/variant_compare.py).
# Resumes: finished runs return at once, killed ones continue.
set -euo pipefail

cd "$(dirname "$0")/.."
study="${1:?usage: scripts/subpolicy_variant.sh STUDY OUT SET...}"
out="${2:?usage: scripts/subpolicy_variant.sh STUDY OUT SET...}"
shift 2
[ $# -gt 0 ] || { echo "subpolicy_variant: give at least one BC setting (KEY=V)" >&2; exit 2; }
nmc="${NMC:-./build/release/apps/nmc/nmc}"
[ -x "$nmc" ] || { echo "subpolicy_variant: build first (scripts/bootstrap.sh build)" >&2; exit 2; }
for f in data/dataset.json cnn.ckpt rl; do
  [ -e "$study/$f" ] || { echo "subpolicy_variant: $study/$f is missing" >&2; exit 2; }
done
rl_steps="${RL_STEPS:-200000}"
seeds="${SUB_RL_SEEDS:-3}"
common=(--data "$study/data" --cnn "$study/cnn.ckpt")
mkdir -p "$out/rl"
t0=$(date +%s)

echo "=== subpolicy_variant: behaviour cloning ($*) ==="
"$nmc" train bc "${common[@]}" --model subpolicies --out "$out/subpolicies.ckpt" --set "$@"
# Seed by seed, so that a stopped run leaves whole seeds behind.
for seed in $(seq 1 "$seeds"); do
  chain="$out/subpolicies.ckpt"
  for task in exit-room find-room find-object; do
    init="$out/subpolicies.ckpt"
    [ "$seed" -ne 1 ] || init="$chain"
    echo "=== subpolicy_variant: RL $task seed $seed ==="
    "$nmc" train rl "${common[@]}" --model subpolicies --task "$task" --init "$init" \
      --out "$out/rl/sub_${task}_bc_s$seed.ckpt" --set "env_steps=$rl_steps" "seed=$seed"
    chain="$out/rl/sub_${task}_bc_s$seed.ckpt"
  done
done
chain="$out/rl/sub_find-object_bc_s1.ckpt"

echo "=== subpolicy_variant: evaluation ==="
"$nmc" eval subpolicies "${common[@]}" --subpolicies "$out/subpolicies.ckpt" --out "$out/eval_subpolicies.json"
"$nmc" eval subpolicies "${common[@]}" --subpolicies "$chain" --label rl --out "$out/eval_subpolicies_rl.json"
# NMC with the study's fine-tuned master (trained over the study's own
# sub-policies, not these) on the variant's, for how often it gets stuck.
[ ! -f "$study/rl/master.ckpt" ] || "$nmc" eval eqa "${common[@]}" --vqa "$study/vqa.ckpt" --out "$out/eval" \
  --model nmc --master "$study/rl/master.ckpt" --subpolicies "$chain" \
  --label "NMC (BC+A3C) master over the variant's sub-policies"
python3 scripts/variant_compare.py "$study" "$out" > "$out/compare.md"
cat "$out/compare.md"
echo "subpolicy_variant: done in $(( $(date +%s) - t0 )) s"
