#!/usr/bin/env bash
# The learning-rate sweep of the master's A2C and PACMAN's REINFORCE on
# validation (docs/training.md, "Equal RL budgets"), on the outputs of a
# pipeline run (its dataset, CNN, VQA and BC checkpoints):
#   scripts/lr_sweep.sh PIPELINE_OUT SWEEP_OUT
# Each learning rate is one RL run of the master (on SUBPOLICIES, default
# the BC sub-policies) and of PACMAN (at NMC's whole RL budget: three
# sub-policy runs plus the master's), seed 1; SWEEP_OUT/summary.md lists
# every run's validation accuracy over its run (scripts/lr_sweep_summary.py)
# and the rate each agent keeps. Resumable: a finished run returns at once.
#   MASTER_LRS="1e-4 3e-4 1e-3" PACMAN_LRS="1e-5 1e-4 1e-3"
#   MASTER_RL_STEPS=150000 PACMAN_RL_STEPS=(3 x RL_STEPS + MASTER_RL_STEPS)
#   MASTER_SETS="episodes_per_update=8" (as scripts/pipeline.sh runs the master)
set -euo pipefail
cd "$(dirname "$0")/.."
[ $# -eq 2 ] || { echo "usage: scripts/lr_sweep.sh PIPELINE_OUT SWEEP_OUT" >&2; exit 2; }
in="$1"
out="$2"
nmc="${NMC:-./build/release/apps/nmc/nmc}"
[ -x "$nmc" ] || { echo "lr_sweep: build first (scripts/bootstrap.sh build)" >&2; exit 2; }
for f in data/dataset.json cnn.ckpt vqa.ckpt master.ckpt pacman.ckpt subpolicies.ckpt; do
  [ -e "$in/$f" ] || { echo "lr_sweep: $in/$f is missing (run scripts/pipeline.sh first)" >&2; exit 2; }
done
master_steps="${MASTER_RL_STEPS:-150000}"
pacman_steps="${PACMAN_RL_STEPS:-$(( 3 * ${RL_STEPS:-200000} + master_steps ))}"
subs="${SUBPOLICIES:-$in/subpolicies.ckpt}"
mkdir -p "$out"
common=(--data "$in/data" --cnn "$in/cnn.ckpt" --vqa "$in/vqa.ckpt")
for lr in ${MASTER_LRS:-1e-4 3e-4 1e-3}; do
  echo "=== lr_sweep: master lr=$lr ($master_steps env steps) ==="
  $nmc train rl "${common[@]}" --model master --init "$in/master.ckpt" --subpolicies "$subs" \
    --out "$out/master_lr$lr.ckpt" --set "env_steps=$master_steps" "lr=$lr" seed=1 \
    ${MASTER_SETS:-episodes_per_update=8}
done
for lr in ${PACMAN_LRS:-1e-5 1e-4 1e-3}; do
  echo "=== lr_sweep: PACMAN lr=$lr ($pacman_steps env steps) ==="
  $nmc train rl "${common[@]}" --model pacman --init "$in/pacman.ckpt" \
    --out "$out/pacman_lr$lr.ckpt" --set "env_steps=$pacman_steps" "pacman_lr=$lr" seed=1 ${PACMAN_SETS:-}
done
python3 scripts/lr_sweep_summary.py "$out" > "$out/summary.md"
cat "$out/summary.md"
