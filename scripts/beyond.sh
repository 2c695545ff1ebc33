#!/usr/bin/env bash
# Beyond the paper (docs/training.md, "Beyond the paper"), on top of
# a finished study (scripts/pipeline.sh PRESET STUDY):
#   scripts/beyond.sh STUDY [OUT]          (default OUT: STUDY/beyond)
# Its parts (STEPS, in this order; default all), each adding its rows to
# Table 1 on test (the study's rows copied first) as soon as it is trained:
#   dagger_sub     DAgger (nmc train dagger) for the sub-policies from the
#                  study's BC sub-policies; eval subpolicies on val; the row
#                  NMC (BC+DAgger sub-policies) (the BC master on them);
#   dagger_pacman  DAgger for PACMAN from its BC checkpoint: PACMAN (BC+DAgger);
#   dagger_master  DAgger for the master from its BC checkpoint on the DAgger
#                  sub-policies: NMC (BC+DAgger);
#   dagger_rl      the DAgger+RL rows at their paper row's environment-step
#                  budget (pipeline.sh: 3 x RL_STEPS + MASTER_RL_STEPS for
#                  NMC's RL and PACMAN's REINFORCE alike): the 4-round
#                  DAgger runs alone use about that much, so these rows take
#                  one DAgger round (dagger1_*) and give RL the rest of each
#                  model's budget (the sub-policies' round against their
#                  three runs, a third each, in the chain exit-room ->
#                  find-room -> find-object; the master's against the
#                  master's run on them; PACMAN's against its REINFORCE), RL
#                  seed 1 and the study's RL settings: NMC (BC+DAgger+A3C),
#                  PACMAN (BC+DAgger+REINFORCE); then RL seeds 2..RL_SEEDS
#                  (default 3) of the master and PACMAN, as the paper rows'
#                  ("... seed 2"), and both "+ agent-view VQA" once that is
#                  trained;
#   dagger_master_answer  the master's DAgger (MASTER_DAGGER_SETS) with
#                  answer_after_find_object: after a find-object call that
#                  stopped in the target's room the label is answer, not the
#                  planner's find-object again: NMC (BC+DAgger, answer label);
#   agent_view     the agent-view VQA: the study's fine-tuned agents (NMC
#                  (BC+A3C), PACMAN (BC+REINFORCE)) and the random agent
#                  answer every train and val question from its T-k spawns;
#                  the VQA model is trained again (the study's settings) on
#                  the expert's frames and the frames these episodes ended
#                  on, and once more without the random agent's ("agents
#                  only"; AV_RANDOM=0 trains only that one); the study's rows
#                  and the DAgger rows trained so far "+ agent-view VQA";
#   select         every agent row so far (not random or oracle) again on
#                  val (OUT/eval_val), and the best by T-30 + T-50 accuracy
#                  there in OUT/best.json, with the `nmc models ship` line
#                  that ships it beside the paper rows.
# Then the paired comparisons whose two rows are in the table, and
# OUT/eval/table1.md.
# Every step resumes; a finished step returns at once. A training step whose
# report (CKPT.json) is in OUT, and a row already in OUT/eval/table1.json,
# are skipped, so that a study's finished parts carried in git
# (results/paper/beyond/) need not run again on a fresh machine. Two
# invocations with disjoint STEPS may run at once (THREADS=1 each on two
# cores): Table 1's writers take turns (flock).
# DAGGER_SETS (sub-policies), PACMAN_DAGGER_SETS, MASTER_DAGGER_SETS,
# MASTER_SETS, PACMAN_SETS and VQA_EPOCHS override the defaults; AV_RATIO=R
# (default 0: all) caps the agent-view examples at R per expert example
# (train vqa --agent-view-ratio); THREADS=N sets every command's threads.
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
steps="${STEPS:-dagger_sub dagger_pacman dagger_master dagger_rl dagger_master_answer agent_view select}"
for s in $steps; do
  case "$s" in dagger_sub|dagger_pacman|dagger_master|dagger_rl|dagger_master_answer|agent_view|select) ;;
    *) echo "beyond: STEPS: unknown step '$s'" >&2; exit 2 ;; esac
done
want() { [[ " $steps " == *" $1 "* ]]; }
mkdir -p "$out/rl" "$out/eval"
step() { echo; echo "=== beyond: $* ==="; }
t0=$(date +%s)
data="$study/data"
common=(--data "$data" --cnn "$study/cnn.ckpt")
sub_rl="$study/rl/sub_find-object_bc_s1.ckpt"
vqa_epochs="${VQA_EPOCHS:-200}"
threads=()      # THREADS=N: each command's threads
bc_threads=()
if [ -n "${THREADS:-}" ]; then threads=(--threads "$THREADS"); bc_threads=("bc.threads=$THREADS"); fi
slug() { echo "$1" | tr 'A-Z' 'a-z' | sed 's/[^a-z0-9]\{1,\}/_/g; s/^_//; s/_$//'; }
# dagger CKPT SETS... -- ARGS...: train dagger unless its report is there.
dagger() {
  local ckpt="$1"; shift
  local sets=()
  while [ "$1" != "--" ]; do sets+=("$1"); shift; done
  shift
  [ -f "$ckpt.json" ] && { echo "beyond: $ckpt done"; return 0; }
  sets+=(${bc_threads[@]+"${bc_threads[@]}"})
  "$nmc" train dagger "${common[@]}" --out "$ckpt" "$@" ${sets[@]+--set "${sets[@]}"} > /dev/null
}
# rl CKPT ARGS...: train rl unless its report is there.
rl() {
  local ckpt="$1"; shift
  [ -f "$ckpt.json" ] && { echo "beyond: $ckpt done"; return 0; }
  "$nmc" train rl "${common[@]}" --out "$ckpt" "$@" > /dev/null
}
# row LABEL ARGS...: one Table 1 row on test (eval eqa) unless it is in the
# table already; the table's writers take turns.
[ -f "$out/eval/table1.json" ] || python3 scripts/table1_io.py copy "$study/eval/table1.json" "$out/eval/table1.json"
have_row() {  # LABEL [TABLE1_JSON, default OUT/eval/table1.json]
  local t="${2:-$out/eval/table1.json}"
  [ -f "$t" ] && python3 -c 'import json,sys; sys.exit(sys.argv[2] not in json.load(open(sys.argv[1]))["rows"])' "$t" "$1"
}
tsv() { local IFS=$'\t'; echo "$*"; }  # one tab-separated line
# Each row's agent (its flags) goes in OUT/eval/rows.tsv for the selection.
row() {
  local label="$1"; shift
  grep -q -F "$label"$'\t' "$out/eval/rows.tsv" 2>/dev/null ||
    (exec 8>> "$out/eval/.lock"; flock 8; tsv "$label" "$@" >> "$out/eval/rows.tsv")
  have_row "$label" && { echo "beyond: row '$label' done"; return 0; }
  flock "$out/eval/.lock" "$nmc" eval eqa "${common[@]}" --out "$out/eval" ${threads[@]+"${threads[@]}"} \
    "$@" --label "$label" > /dev/null
  echo "beyond: row '$label'"
}
rl_steps="${RL_STEPS:-200000}"
master_rl_steps="${MASTER_RL_STEPS:-150000}"
budget=$(( 3 * rl_steps + master_rl_steps ))
steps_of() { python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["env_steps"])' "$1.json"; }
# The DAgger rows trained so far "+ agent-view VQA", once that model is
# trained (agent_view); called by every part that trains either.
dagger_av_rows() {
  [ -f "$out/vqa_agent_view.ckpt.json" ] || return 0
  local av=(--vqa "$out/vqa_agent_view.ckpt")
  if [ -f "$out/dagger_master.ckpt.json" ]; then
    row "NMC (BC+DAgger) + agent-view VQA" "${av[@]}" --master "$out/dagger_master.ckpt" \
      --subpolicies "$out/dagger_subpolicies.ckpt" --model nmc
  fi
  if [ -f "$out/dagger_pacman.ckpt.json" ]; then
    row "PACMAN (BC+DAgger) + agent-view VQA" "${av[@]}" --pacman "$out/dagger_pacman.ckpt" --model pacman
  fi
  if [ -f "$out/rl/master_dagger.ckpt.json" ]; then
    row "NMC (BC+DAgger+A3C) + agent-view VQA" "${av[@]}" --master "$out/rl/master_dagger.ckpt" \
      --subpolicies "$out/rl/sub_find-object_dagger.ckpt" --model nmc
  fi
  if [ -f "$out/rl/pacman_dagger.ckpt.json" ]; then
    row "PACMAN (BC+DAgger+REINFORCE) + agent-view VQA" "${av[@]}" --pacman "$out/rl/pacman_dagger.ckpt" \
      --model pacman
  fi
  if [ -f "$out/dagger_master_answer.ckpt.json" ]; then
    row "NMC (BC+DAgger, answer label) + agent-view VQA" "${av[@]}" --master "$out/dagger_master_answer.ckpt" \
      --subpolicies "$out/dagger_subpolicies.ckpt" --model nmc
  fi
}
read -r -a dagger_sets <<< "${DAGGER_SETS:-}"
read -r -a pacman_dagger_sets <<< "${PACMAN_DAGGER_SETS:-}"
read -r -a master_dagger_sets <<< "${MASTER_DAGGER_SETS:-}"
read -r -a master_sets <<< "${MASTER_SETS:-episodes_per_update=8 lr=1e-4}"
read -r -a pacman_sets <<< "${PACMAN_SETS:-pacman_lr=1e-4}"

if want dagger_sub; then
  step "DAgger: sub-policies"
  dagger "$out/dagger_subpolicies.ckpt" ${dagger_sets[@]+"${dagger_sets[@]}"} -- \
    --init "$study/subpolicies.ckpt"
  [ -f "$out/eval_subpolicies_dagger.json" ] ||
    "$nmc" eval subpolicies "${common[@]}" ${threads[@]+"${threads[@]}"} \
      --subpolicies "$out/dagger_subpolicies.ckpt" --label dagger --out "$out/eval_subpolicies_dagger.json"
  row "NMC (BC+DAgger sub-policies)" --vqa "$study/vqa.ckpt" --master "$study/master.ckpt" \
    --subpolicies "$out/dagger_subpolicies.ckpt" --model nmc
fi
if want dagger_pacman; then
  step "DAgger: PACMAN"
  dagger "$out/dagger_pacman.ckpt" ${pacman_dagger_sets[@]+"${pacman_dagger_sets[@]}"} -- \
    --model pacman --init "$study/pacman.ckpt"
  row "PACMAN (BC+DAgger)" --vqa "$study/vqa.ckpt" --pacman "$out/dagger_pacman.ckpt" --model pacman
fi
if want dagger_master; then
  step "DAgger: the master, on the DAgger sub-policies"
  [ -f "$out/dagger_subpolicies.ckpt.json" ] || { echo "beyond: dagger_master needs dagger_sub first" >&2; exit 2; }
  dagger "$out/dagger_master.ckpt" ${master_dagger_sets[@]+"${master_dagger_sets[@]}"} -- \
    --model master --init "$study/master.ckpt" --subpolicies "$out/dagger_subpolicies.ckpt"
  row "NMC (BC+DAgger)" --vqa "$study/vqa.ckpt" --master "$out/dagger_master.ckpt" \
    --subpolicies "$out/dagger_subpolicies.ckpt" --model nmc
fi
if want dagger_rl; then
  step "DAgger+RL at the paper rows' budget: one DAgger round, RL for the rest"
  dagger "$out/dagger1_subpolicies.ckpt" iterations=1 ${dagger_sets[@]+"${dagger_sets[@]}"} -- \
    --init "$study/subpolicies.ckpt"
  dagger "$out/dagger1_master.ckpt" iterations=1 ${master_dagger_sets[@]+"${master_dagger_sets[@]}"} -- \
    --model master --init "$study/master.ckpt" --subpolicies "$out/dagger1_subpolicies.ckpt"
  dagger "$out/dagger1_pacman.ckpt" iterations=1 ${pacman_dagger_sets[@]+"${pacman_dagger_sets[@]}"} -- \
    --model pacman --init "$study/pacman.ckpt"
  # Each DAgger round counts against its own model's RL: the sub-policies'
  # against the three sub-policy runs (a third each), the master's against
  # the master's run.
  sub_left=$(( rl_steps - $(steps_of "$out/dagger1_subpolicies.ckpt") / 3 ))
  master_left=$(( master_rl_steps - $(steps_of "$out/dagger1_master.ckpt") ))
  pacman_left=$(( budget - $(steps_of "$out/dagger1_pacman.ckpt") ))
  [ "$master_left" -gt 0 ] || { echo "beyond: the master's DAgger round used its whole RL budget" >&2; exit 2; }
  echo "beyond: NMC RL after DAgger: 3 x $sub_left + $master_left env steps; PACMAN's: $pacman_left"
  rl_threads=()
  [ -z "${THREADS:-}" ] || rl_threads=("threads=$THREADS")
  chain="$out/dagger1_subpolicies.ckpt"
  for task in exit-room find-room find-object; do
    rl "$out/rl/sub_${task}_dagger.ckpt" --model subpolicies --task "$task" --init "$chain" \
      --set "env_steps=$sub_left" seed=1 ${rl_threads[@]+"${rl_threads[@]}"}
    chain="$out/rl/sub_${task}_dagger.ckpt"
  done
  rl "$out/rl/master_dagger.ckpt" --model master --init "$out/dagger1_master.ckpt" --subpolicies "$chain" \
    --vqa "$study/vqa.ckpt" --set "env_steps=$master_left" seed=1 "${master_sets[@]}" \
    ${rl_threads[@]+"${rl_threads[@]}"}
  rl "$out/rl/pacman_dagger.ckpt" --model pacman --init "$out/dagger1_pacman.ckpt" --vqa "$study/vqa.ckpt" \
    --set "env_steps=$pacman_left" seed=1 "${pacman_sets[@]}" ${rl_threads[@]+"${rl_threads[@]}"}
  row "NMC (BC+DAgger+A3C)" --vqa "$study/vqa.ckpt" --master "$out/rl/master_dagger.ckpt" \
    --subpolicies "$out/rl/sub_find-object_dagger.ckpt" --model nmc
  row "PACMAN (BC+DAgger+REINFORCE)" --vqa "$study/vqa.ckpt" --pacman "$out/rl/pacman_dagger.ckpt" \
    --model pacman
  # RL seeds 2..RL_SEEDS, as the paper rows' (pipeline.sh): the master's
  # and PACMAN's RL again from the same DAgger round, the master on seed
  # 1's sub-policies.
  for seed in $(seq 2 "${RL_SEEDS:-3}"); do
    rl "$out/rl/master_dagger_s$seed.ckpt" --model master --init "$out/dagger1_master.ckpt" \
      --subpolicies "$chain" --vqa "$study/vqa.ckpt" --set "env_steps=$master_left" "seed=$seed" \
      "${master_sets[@]}" ${rl_threads[@]+"${rl_threads[@]}"}
    rl "$out/rl/pacman_dagger_s$seed.ckpt" --model pacman --init "$out/dagger1_pacman.ckpt" \
      --vqa "$study/vqa.ckpt" --set "env_steps=$pacman_left" "seed=$seed" "${pacman_sets[@]}" \
      ${rl_threads[@]+"${rl_threads[@]}"}
    row "NMC (BC+DAgger+A3C) seed $seed" --vqa "$study/vqa.ckpt" --master "$out/rl/master_dagger_s$seed.ckpt" \
      --subpolicies "$chain" --model nmc
    row "PACMAN (BC+DAgger+REINFORCE) seed $seed" --vqa "$study/vqa.ckpt" \
      --pacman "$out/rl/pacman_dagger_s$seed.ckpt" --model pacman
  done
  dagger_av_rows
fi
if want dagger_master_answer; then
  step "DAgger: the master, labelled answer after find-object in the target's room"
  [ -f "$out/dagger_subpolicies.ckpt.json" ] ||
    { echo "beyond: dagger_master_answer needs dagger_sub first" >&2; exit 2; }
  dagger "$out/dagger_master_answer.ckpt" answer_after_find_object=true \
    ${master_dagger_sets[@]+"${master_dagger_sets[@]}"} -- \
    --model master --init "$study/master.ckpt" --subpolicies "$out/dagger_subpolicies.ckpt"
  row "NMC (BC+DAgger, answer label)" --vqa "$study/vqa.ckpt" --master "$out/dagger_master_answer.ckpt" \
    --subpolicies "$out/dagger_subpolicies.ckpt" --model nmc
  dagger_av_rows
fi
if want agent_view; then
  step "agent-view VQA: the fine-tuned agents' (and the random agent's) own episodes on train and val"
  # The random agent's episodes show it views with nothing of the target:
  # with them the model can learn to fall back on the question (AV_RANDOM=0
  # leaves them out). A second model without them ("agents only") is
  # trained and evaluated beside it, so the table says what they bought.
  agents_traces=()
  random_traces=()
  for split in train val; do
    dir="$out/agent_view_$split"
    for agent_row in "NMC (BC+A3C)" "PACMAN (BC+REINFORCE)" random; do
      s=$(slug "$agent_row")
      # (not needed once the models they train are there: beyond_carry.sh
      # carries the models, not these traces)
      if [ ! -f "$dir/traces_$s.json" ] && { [ ! -f "$out/vqa_agent_view.ckpt.json" ] ||
           { [ "${AV_RANDOM:-1}" = 1 ] && [ ! -f "$out/vqa_agent_view_agents_only.ckpt.json" ]; }; }; then
        case "$agent_row" in
          "NMC (BC+A3C)") agent=(--master "$study/rl/master.ckpt" --subpolicies "$sub_rl" --model nmc) ;;
          random) agent=(--model random) ;;
          *) agent=(--pacman "$study/rl/pacman.ckpt" --model pacman) ;;
        esac
        "$nmc" eval eqa "${common[@]}" --vqa "$study/vqa.ckpt" --split "$split" --out "$dir" \
          ${threads[@]+"${threads[@]}"} "${agent[@]}" --label "$agent_row" > /dev/null
      fi
      if [ "$agent_row" = random ]; then random_traces+=("$dir/traces_$s.json")
      else agents_traces+=("$dir/traces_$s.json"); fi
    done
  done
  vqa_threads=()
  [ -z "${THREADS:-}" ] || vqa_threads=("threads=$THREADS")
  av_vqa() {  # CKPT TRACES...: train and evaluate one agent-view VQA model
    local ckpt="$1"; shift
    [ -f "$ckpt.json" ] ||
      "$nmc" train vqa "${common[@]}" --out "$ckpt" --set "epochs=$vqa_epochs" \
        ${vqa_threads[@]+"${vqa_threads[@]}"} --agent-view-ratio "${AV_RATIO:-0}" --agent-traces "$@" > /dev/null
    [ -f "${ckpt%.ckpt}_eval.json" ] ||
      "$nmc" eval vqa "${common[@]}" --checkpoint "$ckpt" --json "${ckpt%.ckpt}_eval.json" \
        > "${ckpt%.ckpt}_eval.txt"
  }
  if [ "${AV_RANDOM:-1}" = 1 ]; then
    av_vqa "$out/vqa_agent_view.ckpt" "${agents_traces[@]}" "${random_traces[@]}"
    av_vqa "$out/vqa_agent_view_agents_only.ckpt" "${agents_traces[@]}"
    only=(--vqa "$out/vqa_agent_view_agents_only.ckpt")
    row "NMC (BC+A3C) + agent-view VQA (agents only)" "${only[@]}" --master "$study/rl/master.ckpt" \
      --subpolicies "$sub_rl" --model nmc
    row "PACMAN (BC+REINFORCE) + agent-view VQA (agents only)" "${only[@]}" --pacman "$study/rl/pacman.ckpt" \
      --model pacman
    row "random + agent-view VQA (agents only)" "${only[@]}" --model random
    row "oracle + agent-view VQA (agents only)" "${only[@]}" --model oracle
  else
    av_vqa "$out/vqa_agent_view.ckpt" "${agents_traces[@]}"
  fi
  av=(--vqa "$out/vqa_agent_view.ckpt")
  row "NMC (BC) + agent-view VQA" "${av[@]}" --master "$study/master.ckpt" \
    --subpolicies "$study/subpolicies.ckpt" --model nmc
  row "NMC (BC+A3C) + agent-view VQA" "${av[@]}" --master "$study/rl/master.ckpt" --subpolicies "$sub_rl" \
    --model nmc
  row "PACMAN (BC) + agent-view VQA" "${av[@]}" --pacman "$study/pacman.ckpt" --model pacman
  row "PACMAN (BC+REINFORCE) + agent-view VQA" "${av[@]}" --pacman "$study/rl/pacman.ckpt" --model pacman
  row "random + agent-view VQA" "${av[@]}" --model random
  row "oracle + agent-view VQA" "${av[@]}" --model oracle
  dagger_av_rows
fi

if want select; then
  step "the best row on validation (T-30 + T-50 accuracy): every agent row on val"
  mkdir -p "$out/eval_val"
  {
    tsv "NMC (BC+A3C)" --vqa "$study/vqa.ckpt" --master "$study/rl/master.ckpt" --subpolicies "$sub_rl" \
      --model nmc
    tsv "PACMAN (BC+REINFORCE)" --vqa "$study/vqa.ckpt" --pacman "$study/rl/pacman.ckpt" --model pacman
    grep -v -E '^(random|oracle)( |'$'\t'')' "$out/eval/rows.tsv" || true
  } > "$out/eval_val/candidates.tsv"
  while IFS=$'\t' read -r -a f; do
    label="${f[0]}"
    have_row "$label" "$out/eval_val/table1.json" && continue
    "$nmc" eval eqa "${common[@]}" --split val --out "$out/eval_val" ${threads[@]+"${threads[@]}"} \
      "${f[@]:1}" --label "$label" > /dev/null
    echo "beyond: val row '$label'"
  done < "$out/eval_val/candidates.tsv"
  python3 scripts/best_row.py "$out/eval_val/table1.json" "$out/eval_val/candidates.tsv" "$study" \
    > "$out/best.json.partial"
  mv "$out/best.json.partial" "$out/best.json"
  python3 -c 'import json,sys; b=json.load(open(sys.argv[1])); print("beyond: best on val:", b["label"]); print(b["ship"])' \
    "$out/best.json"
fi

step "paired comparisons (those whose rows are in Table 1)"
cmp() {  # a, b, file
  have_row "$1" && have_row "$2" || return 0
  flock "$out/eval/.lock" "$nmc" eval compare --table "$out/eval/table1.json" --a "$1" --b "$2" \
    --json "$out/eval/$3.json" > "$out/eval/$3.txt"
}
cmp "NMC (BC+DAgger sub-policies)" "NMC (BC)" compare_dagger_sub
cmp "NMC (BC+DAgger)" "NMC (BC)" compare_dagger
cmp "PACMAN (BC+DAgger)" "PACMAN (BC)" compare_dagger_pacman
cmp "NMC (BC+DAgger)" "PACMAN (BC+DAgger)" compare_dagger_nmc_pacman
cmp "NMC (BC+DAgger+A3C)" "NMC (BC+A3C)" compare_dagger_rl
cmp "PACMAN (BC+DAgger+REINFORCE)" "PACMAN (BC+REINFORCE)" compare_dagger_rl_pacman
cmp "NMC (BC+DAgger+A3C)" "PACMAN (BC+DAgger+REINFORCE)" compare_dagger_rl_nmc_pacman
for seed in $(seq 2 "${RL_SEEDS:-3}"); do  # the same RL seed on both sides
  cmp "NMC (BC+DAgger+A3C) seed $seed" "NMC (BC+A3C) seed $seed" "compare_dagger_rl_s$seed"
  cmp "PACMAN (BC+DAgger+REINFORCE) seed $seed" "PACMAN (BC+REINFORCE) seed $seed" "compare_dagger_rl_pacman_s$seed"
done
cmp "NMC (BC+DAgger, answer label)" "NMC (BC+DAgger)" compare_dagger_answer_label
cmp "NMC (BC+DAgger+A3C) + agent-view VQA" "NMC (BC+A3C)" compare_dagger_rl_av
cmp "PACMAN (BC+DAgger+REINFORCE) + agent-view VQA" "PACMAN (BC+REINFORCE)" compare_dagger_rl_pacman_av
cmp "NMC (BC+DAgger) + agent-view VQA" "NMC (BC)" compare_dagger_av
cmp "PACMAN (BC+DAgger) + agent-view VQA" "PACMAN (BC)" compare_dagger_pacman_av
for r in "NMC (BC)" "NMC (BC+A3C)" "PACMAN (BC)" "PACMAN (BC+REINFORCE)" random oracle; do
  cmp "$r + agent-view VQA" "$r" "compare_av_$(slug "$r")"
  cmp "$r + agent-view VQA" "$r + agent-view VQA (agents only)" "compare_av_random_views_$(slug "$r")"
done
python3 scripts/table1_compact.py "$out/eval/table1.json" | tee "$out/eval/table1.md"
echo
echo "beyond: done in $(( $(date +%s) - t0 )) s; Table 1: $out/eval/table1.json"
