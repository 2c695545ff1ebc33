#!/usr/bin/env bash
# Beyond the paper (issue 22; docs/training.md, "Beyond the paper"), on top of
# a finished study (scripts/pipeline.sh PRESET STUDY):
#   scripts/beyond.sh STUDY [OUT]          (default OUT: STUDY/beyond)
# 1. DAgger (nmc train dagger) for the sub-policies from the study's BC
#    sub-policies (their success on val: eval subpolicies), for PACMAN from
#    its BC checkpoint, and for the master from its BC checkpoint on the
#    DAgger sub-policies;
# 2. the agent-view VQA: the study's fine-tuned agents (NMC (BC+A3C), PACMAN
#    (BC+REINFORCE)) answer every train and val question from its T-k
#    spawns; the VQA model is trained again (the study's settings) on the
#    expert's frames and the frames these episodes ended on;
# 3. Table 1 on test: the study's rows (copied), NMC (BC+DAgger), NMC with
#    only its sub-policies DAgger-trained, PACMAN (BC+DAgger), and every row
#    again with the agent-view VQA ("+ agent-view VQA"), with paired
#    comparisons against the rows they extend.
# AV_RATIO=R (default 0: all) caps the agent-view examples at R per expert
# example (train vqa --agent-view-ratio).
# 4. the DAgger+RL rows at their paper row's environment-step budget
#    (pipeline.sh: 3 x RL_STEPS + MASTER_RL_STEPS for NMC's RL and PACMAN's
#    REINFORCE alike): the 4-round DAgger runs alone use about that much, so
#    these rows take one DAgger round (dagger1_*: round 1 of the runs
#    above, rerun) and give RL the rest of each model's budget (the
#    sub-policies' round against their three runs, a third each, in the
#    chain exit-room -> find-room -> find-object; the master's against the
#    master's run on them; PACMAN's against its REINFORCE), RL seed 1 and
#    the study's RL settings.
# Every step resumes; a finished step returns at once.
# DAGGER_SETS (sub-policies), PACMAN_DAGGER_SETS, MASTER_DAGGER_SETS and
# VQA_EPOCHS override the defaults.
set -euo pipefail

cd "$(dirname "$0")/.."
study="${1:?usage: scripts/beyond.sh STUDY [OUT]}"
out="${2:-$study/beyond}"
nmc="${NMC:-./build/release/apps/nmc/nmc}"
[ -x "$nmc" ] || { echo "beyond: build first (scripts/bootstrap.sh build)" >&2; exit 2; }
for f in data/dataset.json cnn.ckpt vqa.ckpt master.ckpt subpolicies.ckpt pacman.ckpt \
         rl/master.ckpt rl/sub_find-object_bc_s1.ckpt rl/pacman.ckpt eval/table1.json; do
  [ -e "$study/$f" ] || { echo "beyond: $study/$f is missing: run scripts/pipeline.sh first" >&2; exit 2; }
done
mkdir -p "$out/rl"
step() { echo; echo "=== beyond: $* ==="; }
t0=$(date +%s)
data="$study/data"
common=(--data "$data" --cnn "$study/cnn.ckpt")
sub_rl="$study/rl/sub_find-object_bc_s1.ckpt"
vqa_epochs="${VQA_EPOCHS:-200}"

step "DAgger: sub-policies"
# shellcheck disable=SC2086
"$nmc" train dagger "${common[@]}" --init "$study/subpolicies.ckpt" --out "$out/dagger_subpolicies.ckpt" \
  ${DAGGER_SETS:+--set $DAGGER_SETS}
"$nmc" eval subpolicies "${common[@]}" --subpolicies "$out/dagger_subpolicies.ckpt" --label dagger \
  --out "$out/eval_subpolicies_dagger.json"
step "DAgger: PACMAN"
# shellcheck disable=SC2086
"$nmc" train dagger "${common[@]}" --model pacman --init "$study/pacman.ckpt" \
  --out "$out/dagger_pacman.ckpt" ${PACMAN_DAGGER_SETS:+--set $PACMAN_DAGGER_SETS}
step "DAgger: the master, on the DAgger sub-policies"
# shellcheck disable=SC2086
"$nmc" train dagger "${common[@]}" --model master --init "$study/master.ckpt" \
  --subpolicies "$out/dagger_subpolicies.ckpt" --out "$out/dagger_master.ckpt" \
  ${MASTER_DAGGER_SETS:+--set $MASTER_DAGGER_SETS}

step "DAgger+RL at the paper rows' budget: one DAgger round, RL for the rest"
rl_steps="${RL_STEPS:-200000}"
master_rl_steps="${MASTER_RL_STEPS:-150000}"
budget=$(( 3 * rl_steps + master_rl_steps ))
steps_of() { python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["env_steps"])' "$1.json"; }
# shellcheck disable=SC2086
"$nmc" train dagger "${common[@]}" --init "$study/subpolicies.ckpt" --out "$out/dagger1_subpolicies.ckpt" \
  --set iterations=1 ${DAGGER_SETS:-} > /dev/null
# shellcheck disable=SC2086
"$nmc" train dagger "${common[@]}" --model master --init "$study/master.ckpt" \
  --subpolicies "$out/dagger1_subpolicies.ckpt" --out "$out/dagger1_master.ckpt" \
  --set iterations=1 ${MASTER_DAGGER_SETS:-} > /dev/null
# shellcheck disable=SC2086
"$nmc" train dagger "${common[@]}" --model pacman --init "$study/pacman.ckpt" \
  --out "$out/dagger1_pacman.ckpt" --set iterations=1 ${PACMAN_DAGGER_SETS:-} > /dev/null
# Each DAgger round counts against its own model's RL: the sub-policies'
# against the three sub-policy runs (a third each), the master's against
# the master's run.
sub_left=$(( rl_steps - $(steps_of "$out/dagger1_subpolicies.ckpt") / 3 ))
master_left=$(( master_rl_steps - $(steps_of "$out/dagger1_master.ckpt") ))
pacman_left=$(( budget - $(steps_of "$out/dagger1_pacman.ckpt") ))
[ "$master_left" -gt 0 ] || { echo "beyond: the master's DAgger round used its whole RL budget" >&2; exit 2; }
echo "beyond: NMC RL after DAgger: 3 x $sub_left + $master_left env steps; PACMAN's: $pacman_left"
chain="$out/dagger1_subpolicies.ckpt"
for task in exit-room find-room find-object; do
  "$nmc" train rl "${common[@]}" --model subpolicies --task "$task" --init "$chain" \
    --out "$out/rl/sub_${task}_dagger.ckpt" --set "env_steps=$sub_left" seed=1 > /dev/null
  chain="$out/rl/sub_${task}_dagger.ckpt"
done
# shellcheck disable=SC2086
"$nmc" train rl "${common[@]}" --model master --init "$out/dagger1_master.ckpt" --subpolicies "$chain" \
  --vqa "$study/vqa.ckpt" --out "$out/rl/master_dagger.ckpt" --set "env_steps=$master_left" seed=1 \
  ${MASTER_SETS:-episodes_per_update=8 lr=1e-4} > /dev/null
# shellcheck disable=SC2086
"$nmc" train rl "${common[@]}" --model pacman --init "$out/dagger1_pacman.ckpt" --vqa "$study/vqa.ckpt" \
  --out "$out/rl/pacman_dagger.ckpt" --set "env_steps=$pacman_left" seed=1 \
  ${PACMAN_SETS:-pacman_lr=1e-4} > /dev/null

step "agent-view VQA: the fine-tuned agents' own episodes on train and val"
traces=()
for split in train val; do
  for row in "NMC (BC+A3C)" "PACMAN (BC+REINFORCE)"; do
    slug=$(echo "$row" | tr 'A-Z' 'a-z' | sed 's/[^a-z0-9]\{1,\}/_/g; s/^_//; s/_$//')
    dir="$out/agent_view_$split"
    if [ ! -f "$dir/traces_$slug.json" ]; then
      if [ "$row" = "NMC (BC+A3C)" ]; then
        agent=(--master "$study/rl/master.ckpt" --subpolicies "$sub_rl" --model nmc)
      else
        agent=(--pacman "$study/rl/pacman.ckpt" --model pacman)
      fi
      "$nmc" eval eqa "${common[@]}" --vqa "$study/vqa.ckpt" --split "$split" --out "$dir" \
        "${agent[@]}" --label "$row" > /dev/null
    fi
    traces+=("$dir/traces_$slug.json")
  done
done
"$nmc" train vqa "${common[@]}" --out "$out/vqa_agent_view.ckpt" --set "epochs=$vqa_epochs" \
  --agent-view-ratio "${AV_RATIO:-0}" --agent-traces "${traces[@]}"
"$nmc" eval vqa "${common[@]}" --checkpoint "$out/vqa_agent_view.ckpt" \
  --json "$out/vqa_agent_view_eval.json" > "$out/vqa_agent_view_eval.txt"

step "Table 1 on test: the study's rows, NMC (BC+DAgger), and each with the agent-view VQA"
mkdir -p "$out/eval"
cp "$study/eval/table1.json" "$out/eval/table1.json"
eqa=("${common[@]}" --out "$out/eval")
"$nmc" eval eqa "${eqa[@]}" --vqa "$study/vqa.ckpt" --master "$study/master.ckpt" \
  --subpolicies "$out/dagger_subpolicies.ckpt" --model nmc --label "NMC (BC+DAgger sub-policies)" > /dev/null
"$nmc" eval eqa "${eqa[@]}" --vqa "$study/vqa.ckpt" --master "$out/dagger_master.ckpt" \
  --subpolicies "$out/dagger_subpolicies.ckpt" --model nmc --label "NMC (BC+DAgger)" > /dev/null
"$nmc" eval eqa "${eqa[@]}" --vqa "$study/vqa.ckpt" --pacman "$out/dagger_pacman.ckpt" --model pacman \
  --label "PACMAN (BC+DAgger)" > /dev/null
"$nmc" eval eqa "${eqa[@]}" --vqa "$study/vqa.ckpt" --master "$out/rl/master_dagger.ckpt" \
  --subpolicies "$out/rl/sub_find-object_dagger.ckpt" --model nmc --label "NMC (BC+DAgger+A3C)" > /dev/null
"$nmc" eval eqa "${eqa[@]}" --vqa "$study/vqa.ckpt" --pacman "$out/rl/pacman_dagger.ckpt" --model pacman \
  --label "PACMAN (BC+DAgger+REINFORCE)" > /dev/null
av=("${eqa[@]}" --vqa "$out/vqa_agent_view.ckpt")
"$nmc" eval eqa "${av[@]}" --master "$study/master.ckpt" --subpolicies "$study/subpolicies.ckpt" \
  --model nmc --label "NMC (BC) + agent-view VQA" > /dev/null
"$nmc" eval eqa "${av[@]}" --master "$out/dagger_master.ckpt" --subpolicies "$out/dagger_subpolicies.ckpt" \
  --model nmc --label "NMC (BC+DAgger) + agent-view VQA" > /dev/null
"$nmc" eval eqa "${av[@]}" --pacman "$out/dagger_pacman.ckpt" --model pacman \
  --label "PACMAN (BC+DAgger) + agent-view VQA" > /dev/null
"$nmc" eval eqa "${av[@]}" --master "$study/rl/master.ckpt" --subpolicies "$sub_rl" \
  --model nmc --label "NMC (BC+A3C) + agent-view VQA" > /dev/null
"$nmc" eval eqa "${av[@]}" --pacman "$study/pacman.ckpt" --model pacman \
  --label "PACMAN (BC) + agent-view VQA" > /dev/null
"$nmc" eval eqa "${av[@]}" --pacman "$study/rl/pacman.ckpt" --model pacman \
  --label "PACMAN (BC+REINFORCE) + agent-view VQA" > /dev/null
"$nmc" eval eqa "${av[@]}" --model random --label "random + agent-view VQA" > /dev/null
"$nmc" eval eqa "${av[@]}" --model oracle --label "oracle + agent-view VQA" | tee "$out/eval/table1.txt"

step "paired comparisons"
cmp() {  # a, b, file
  "$nmc" eval compare --table "$out/eval/table1.json" --a "$1" --b "$2" --json "$out/eval/$3.json" \
    > "$out/eval/$3.txt"
}
cmp "NMC (BC+DAgger sub-policies)" "NMC (BC)" compare_dagger_sub
cmp "NMC (BC+DAgger)" "NMC (BC)" compare_dagger
cmp "PACMAN (BC+DAgger)" "PACMAN (BC)" compare_dagger_pacman
cmp "NMC (BC+DAgger)" "PACMAN (BC+DAgger)" compare_dagger_nmc_pacman
cmp "NMC (BC+DAgger+A3C)" "NMC (BC+A3C)" compare_dagger_rl
cmp "PACMAN (BC+DAgger+REINFORCE)" "PACMAN (BC+REINFORCE)" compare_dagger_rl_pacman
cmp "NMC (BC+DAgger+A3C)" "PACMAN (BC+DAgger+REINFORCE)" compare_dagger_rl_nmc_pacman
cmp "NMC (BC+DAgger) + agent-view VQA" "NMC (BC)" compare_dagger_av
cmp "PACMAN (BC+DAgger) + agent-view VQA" "PACMAN (BC)" compare_dagger_pacman_av
for row in "NMC (BC)" "NMC (BC+A3C)" "PACMAN (BC)" "PACMAN (BC+REINFORCE)" random oracle; do
  slug=$(echo "$row" | tr 'A-Z' 'a-z' | sed 's/[^a-z0-9]\{1,\}/_/g; s/^_//; s/_$//')
  cmp "$row + agent-view VQA" "$row" "compare_av_$slug"
done
echo
echo "beyond: done in $(( $(date +%s) - t0 )) s; Table 1: $out/eval/table1.json"
