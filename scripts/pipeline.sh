#!/usr/bin/env bash
# The whole pipeline on one preset, from nothing to Table 1:
#   scripts/pipeline.sh [tiny|small|paper] [OUT]      (default: small out/small)
# dataset -> multitask CNN -> VQA -> behaviour cloning of the NMC master,
# the sub-policies and PACMAN -> sub-policy, master and full EQA evaluation
# (NMC, PACMAN, random, oracle) -> a rendered episode of each agent.
# then reinforcement fine-tuning (sub-policy A2C+GAE per task, from BC and
# from scratch, RL_SEEDS runs each; the master on the fine-tuned
# sub-policies; PACMAN's REINFORCE), Table 1 with all six rows and bootstrap
# intervals, the paired NMC - PACMAN comparison, Fig. 3 and the HTML study
# report (OUT/report/index.html).
# Training lengths can be shortened for a smoke run:
#   CNN_STEPS=50 VQA_EPOCHS=5 BC_EPOCHS=2 RL_STEPS=2000 MASTER_RL_STEPS=2000 \
#     PACMAN_RL_STEPS=2000 RL_SEEDS=1 scripts/pipeline.sh tiny out/tiny
# SUB_RL_SEEDS (default RL_SEEDS) sets the sub-policy runs per Fig. 3 curve.
# SEED_SUBPOLICIES=1: every sub-policy seed chains its tasks as seed 1 does
# (each run's own task still starts from BC), and the master's RL seed s runs
# on seed s's sub-policies (default: every master seed on seed 1's).
# VQA_SETS="key=value ..." adds settings to the VQA's training (e.g.
# held_out_train_houses=N: docs/training.md, "Selecting on data nothing saw").
# RANKS=N runs every training and evaluation command on N local ranks of a
# group (nmc launch; docs/distributed.md), each with RANK_THREADS threads
# (default: the cores over N); RL's effective batch is then N times
# episodes_per_update.
# Every step resumes: a finished step is skipped or returns at once, and a
# killed training run continues from its last checkpoint.
set -euo pipefail

cd "$(dirname "$0")/.."
preset="${1:-small}"
out="${2:-out/$preset}"
nmc="${NMC:-./build/release/apps/nmc/nmc}"   # NMC= runs a frozen copy (long studies)
[ -x "$nmc" ] || { echo "pipeline: build first (scripts/bootstrap.sh build)" >&2; exit 2; }
mkdir -p "$out"
step() { echo; echo "=== pipeline: $* ==="; }
ranks="${RANKS:-1}"
grp=("$nmc")        # the training and evaluation commands: one process, or N ranks
rank_sets=()        # their thread settings in a group
eval_threads=()
if [ "$ranks" -gt 1 ]; then
  rank_threads="${RANK_THREADS:-$(( $(nproc) / ranks > 0 ? $(nproc) / ranks : 1 ))}"
  grp=("$nmc" launch -n "$ranks" --)
  rank_sets=("threads=$rank_threads")
  eval_threads=(--threads "$rank_threads")
fi
t0=$(date +%s)
cnn_steps="${CNN_STEPS:-3000}"
vqa_epochs="${VQA_EPOCHS:-200}"
bc_sets=()
[ -z "${BC_EPOCHS:-}" ] || bc_sets=("epochs=$BC_EPOCHS")
rl_steps="${RL_STEPS:-200000}"              # per sub-policy run
master_rl_steps="${MASTER_RL_STEPS:-150000}"
# PACMAN's REINFORCE gets NMC's whole RL budget: the three chained
# sub-policy runs plus the master's (docs/training.md, "Equal RL budgets").
pacman_rl_steps="${PACMAN_RL_STEPS:-$(( 3 * rl_steps + master_rl_steps ))}"
rl_seeds="${RL_SEEDS:-3}"                   # runs of the master's and PACMAN's RL
# The master's runs: 8 episodes an update (a master episode is ~70 env steps
# on small, so 64 an update gave 43 updates in 150k steps; docs/training.md)
# and the learning rates the validation sweep kept (results/small/sweep/):
# the master 1e-4 (sub-policies keep 3e-4), PACMAN 1e-4 (EQA's 1e-5 barely
# moved it).
master_sets="${MASTER_SETS:-episodes_per_update=8 lr=1e-4}"
pacman_sets="${PACMAN_SETS:-pacman_lr=1e-4}"
sub_rl_seeds="${SUB_RL_SEEDS:-$rl_seeds}"   # runs per Fig. 3 curve (sub-policies)
seed_subpolicies="${SEED_SUBPOLICIES:-0}"
read -r -a vqa_sets <<< "${VQA_SETS:-}"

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
"${grp[@]}" train cnn --data "$data" --out "$out/cnn.ckpt" --set "steps=$cnn_steps" ${rank_sets[@]+"${rank_sets[@]}"}
step "VQA"
"${grp[@]}" train vqa --data "$data" --cnn "$out/cnn.ckpt" --out "$out/vqa.ckpt" --set "epochs=$vqa_epochs" \
  ${vqa_sets[@]+"${vqa_sets[@]}"} ${rank_sets[@]+"${rank_sets[@]}"}
$nmc eval vqa --data "$data" --cnn "$out/cnn.ckpt" --checkpoint "$out/vqa.ckpt" \
  --json "$out/vqa_eval.json" > "$out/vqa_eval.txt"
# The learned question-only baseline: the same model and training on the
# question alone (its frames replaced by zeros), a Table 1 row below.
"${grp[@]}" train vqa --data "$data" --cnn "$out/cnn.ckpt" --out "$out/vqa_question_only.ckpt" \
  --set "epochs=$vqa_epochs" question_only=true ${vqa_sets[@]+"${vqa_sets[@]}"} ${rank_sets[@]+"${rank_sets[@]}"}

bc_all=(${bc_sets[@]+"${bc_sets[@]}"} ${rank_sets[@]+"${rank_sets[@]}"})
for model in master subpolicies pacman; do
  step "behaviour cloning: $model"
  "${grp[@]}" train bc --data "$data" --cnn "$out/cnn.ckpt" --model "$model" --out "$out/$model.ckpt" \
    ${bc_all[@]+--set "${bc_all[@]}"}
done

step "reinforcement fine-tuning: sub-policies"
rl="$out/rl"
mkdir -p "$rl"
# Seed 1 chains the tasks (exit-room from BC, find-room from that, ...), so
# its last checkpoint holds all three fine-tuned sub-policies for NMC
# (BC+A3C); every run's evaluation at step 0 is still its task's BC policy.
declare -A chain  # seed -> the checkpoint its next task starts from
for task in exit-room find-room find-object; do
  for seed in $(seq 1 "$sub_rl_seeds"); do
    init="$out/subpolicies.ckpt"
    if [ "$seed" -eq 1 ] || [ "$seed_subpolicies" = 1 ]; then init="${chain[$seed]:-$out/subpolicies.ckpt}"; fi
    "${grp[@]}" train rl --data "$data" --cnn "$out/cnn.ckpt" --model subpolicies --task "$task" \
      --init "$init" --out "$rl/sub_${task}_bc_s$seed.ckpt" --set "env_steps=$rl_steps" "seed=$seed" \
      ${rank_sets[@]+"${rank_sets[@]}"}
    "${grp[@]}" train rl --data "$data" --cnn "$out/cnn.ckpt" --model subpolicies --task "$task" \
      --out "$rl/sub_${task}_scratch_s$seed.ckpt" --set "env_steps=$rl_steps" "seed=$seed" \
      ${rank_sets[@]+"${rank_sets[@]}"}
    chain[$seed]="$rl/sub_${task}_bc_s$seed.ckpt"
  done
done
sub_rl="$rl/sub_find-object_bc_s1.ckpt"
sub_rl_of() {  # SEED: the sub-policies the master's RL seed runs on
  if [ "$seed_subpolicies" = 1 ]; then echo "$rl/sub_find-object_bc_s$1.ckpt"; else echo "$sub_rl"; fi
}

step "reinforcement fine-tuning: master (on the fine-tuned sub-policies) and PACMAN's REINFORCE"
# RL_SEEDS runs each; seed 1 is rl/master.ckpt and rl/pacman.ckpt, the
# others rl/master_s<seed>.ckpt and rl/pacman_s<seed>.ckpt.
for seed in $(seq 1 "$rl_seeds"); do
  suffix=""
  [ "$seed" -eq 1 ] || suffix="_s$seed"
  "${grp[@]}" train rl --data "$data" --cnn "$out/cnn.ckpt" --model master --init "$out/master.ckpt" \
    --subpolicies "$(sub_rl_of "$seed")" --vqa "$out/vqa.ckpt" --out "$rl/master$suffix.ckpt" \
    --set "env_steps=$master_rl_steps" "seed=$seed" $master_sets ${rank_sets[@]+"${rank_sets[@]}"}
  "${grp[@]}" train rl --data "$data" --cnn "$out/cnn.ckpt" --model pacman --init "$out/pacman.ckpt" \
    --vqa "$out/vqa.ckpt" --out "$rl/pacman$suffix.ckpt" --set "env_steps=$pacman_rl_steps" "seed=$seed" \
    $pacman_sets ${rank_sets[@]+"${rank_sets[@]}"}
done

step "evaluation"
mkdir -p "$out/eval"
rm -f "$out/eval/table1.json"  # rows are merged across runs: start clean
common=(--data "$data" --cnn "$out/cnn.ckpt")
"${grp[@]}" eval subpolicies "${common[@]}" ${eval_threads[@]+"${eval_threads[@]}"} \
  --subpolicies "$out/subpolicies.ckpt" --out "$out/eval_subpolicies.json"
"${grp[@]}" eval subpolicies "${common[@]}" ${eval_threads[@]+"${eval_threads[@]}"} \
  --subpolicies "$sub_rl" --label rl --out "$out/eval_subpolicies_rl.json"
$nmc eval master "${common[@]}" --master "$out/master.ckpt"
eqa=("${common[@]}" --vqa "$out/vqa.ckpt" --out "$out/eval")
"${grp[@]}" eval eqa "${eqa[@]}" ${eval_threads[@]+"${eval_threads[@]}"} --pacman "$out/pacman.ckpt" --model pacman --label "PACMAN (BC)"
"${grp[@]}" eval eqa "${eqa[@]}" ${eval_threads[@]+"${eval_threads[@]}"} --pacman "$rl/pacman.ckpt" --model pacman --label "PACMAN (BC+REINFORCE)"
"${grp[@]}" eval eqa "${eqa[@]}" ${eval_threads[@]+"${eval_threads[@]}"} --master "$out/master.ckpt" --subpolicies "$out/subpolicies.ckpt" \
  --model nmc --label "NMC (BC)"
"${grp[@]}" eval eqa "${eqa[@]}" ${eval_threads[@]+"${eval_threads[@]}"} --master "$rl/master.ckpt" --subpolicies "$sub_rl" \
  --model nmc --label "NMC (BC+A3C)"
for seed in $(seq 2 "$rl_seeds"); do
  "${grp[@]}" eval eqa "${eqa[@]}" ${eval_threads[@]+"${eval_threads[@]}"} --pacman "$rl/pacman_s$seed.ckpt" --model pacman \
    --label "PACMAN (BC+REINFORCE) seed $seed"
  "${grp[@]}" eval eqa "${eqa[@]}" ${eval_threads[@]+"${eval_threads[@]}"} --master "$rl/master_s$seed.ckpt" \
    --subpolicies "$(sub_rl_of "$seed")" --model nmc --label "NMC (BC+A3C) seed $seed"
done
"${grp[@]}" eval eqa "${common[@]}" --vqa "$out/vqa_question_only.ckpt" --out "$out/eval" \
  ${eval_threads[@]+"${eval_threads[@]}"} --model random --label "question-only (learned)"
"${grp[@]}" eval eqa "${eqa[@]}" ${eval_threads[@]+"${eval_threads[@]}"} --model random oracle | tee "$out/eval/table1.txt"

step "Fig. 3"
$nmc plot fig3 "$rl"/sub_*_s*.ckpt.history.json --random "$out/eval_subpolicies.json" \
  --master-bc "$out/master.ckpt.last" --out "$out/fig3"

step "episodes"
for row in nmc_bc_a3c pacman_bc_reinforce nmc_bc pacman_bc; do
  # The first T-30 episode of the test split.
  $nmc episode render --traces "$out/eval/traces_$row.json" --data "$data" --index 1 \
    --out "$out/episodes/$row"
done
step "paired comparison and the study report"
$nmc eval compare --table "$out/eval/table1.json" --a "NMC (BC+A3C)" --b "PACMAN (BC+REINFORCE)" \
  --json "$out/eval/compare.json" | tee "$out/eval/compare.txt"
$nmc report "$out" --out "$out/report" --title "NMC study ($preset preset)"

echo
echo "pipeline: done in $(( $(date +%s) - t0 )) s; Table 1: $out/eval/table1.json"
