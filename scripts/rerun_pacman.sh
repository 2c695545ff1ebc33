#!/usr/bin/env bash
# PACMAN's rows of a committed study trained again with today's code, on
# the study's own dataset, CNN and VQA (the shipped models), with the
# settings scripts/pipeline.sh gives them:
#   scripts/rerun_pacman.sh STUDY [OUT]      (default OUT: STUDY/pacman_rerun)
# STUDY is a study folder (scripts/study_from_models.sh builds one from
# models/); OUT gets pacman.ckpt (BC), rl/pacman{,_s2,_s3}.ckpt
# (REINFORCE, RL_SEEDS runs of PACMAN_RL_STEPS env steps, default NMC's
# whole RL budget as in the pipeline) and eval/table1.json with the four
# rows under the pipeline's labels. What a study's README reports as "the
# figure today's code gives" for rows named in its not_reproduced.
# Resumes: finished runs return at once, killed ones continue.
set -euo pipefail

cd "$(dirname "$0")/.."
study="${1:?usage: scripts/rerun_pacman.sh STUDY [OUT]}"
out="${2:-$study/pacman_rerun}"
nmc="${NMC:-./build/release/apps/nmc/nmc}"
[ -x "$nmc" ] || { echo "rerun_pacman: build first (scripts/bootstrap.sh build)" >&2; exit 2; }
for f in data/dataset.json cnn.ckpt vqa.ckpt; do
  [ -e "$study/$f" ] || { echo "rerun_pacman: $study/$f is missing" >&2; exit 2; }
done
rl_steps="${RL_STEPS:-200000}"
master_rl_steps="${MASTER_RL_STEPS:-150000}"
pacman_rl_steps="${PACMAN_RL_STEPS:-$(( 3 * rl_steps + master_rl_steps ))}"
rl_seeds="${RL_SEEDS:-3}"
pacman_sets="${PACMAN_SETS:-pacman_lr=1e-4}"
# BC_SETS="policy.sense_blocked=true" trains a variant instead (its rows
# keep the pipeline's labels, in OUT's own table).
bc_sets=()
[ -z "${BC_EPOCHS:-}" ] || bc_sets+=("epochs=$BC_EPOCHS")
[ -z "${BC_SETS:-}" ] || bc_sets+=($BC_SETS)
common=(--data "$study/data" --cnn "$study/cnn.ckpt")
mkdir -p "$out/rl" "$out/eval"
t0=$(date +%s)

echo "=== rerun_pacman: behaviour cloning ==="
"$nmc" train bc "${common[@]}" --model pacman --out "$out/pacman.ckpt" ${bc_sets[@]+--set "${bc_sets[@]}"}
for seed in $(seq 1 "$rl_seeds"); do
  suffix=""
  [ "$seed" -eq 1 ] || suffix="_s$seed"
  echo "=== rerun_pacman: REINFORCE seed $seed ==="
  "$nmc" train rl "${common[@]}" --model pacman --init "$out/pacman.ckpt" --vqa "$study/vqa.ckpt" \
    --out "$out/rl/pacman$suffix.ckpt" --set "env_steps=$pacman_rl_steps" "seed=$seed" $pacman_sets
done

echo "=== rerun_pacman: evaluation ==="
rm -f "$out/eval/table1.json"
eqa=("${common[@]}" --vqa "$study/vqa.ckpt" --out "$out/eval" --model pacman)
"$nmc" eval eqa "${eqa[@]}" --pacman "$out/pacman.ckpt" --label "PACMAN (BC)"
"$nmc" eval eqa "${eqa[@]}" --pacman "$out/rl/pacman.ckpt" --label "PACMAN (BC+REINFORCE)"
for seed in $(seq 2 "$rl_seeds"); do
  "$nmc" eval eqa "${eqa[@]}" --pacman "$out/rl/pacman_s$seed.ckpt" --label "PACMAN (BC+REINFORCE) seed $seed"
done
echo "rerun_pacman: done in $(( $(date +%s) - t0 )) s; rows: $out/eval/table1.json"
