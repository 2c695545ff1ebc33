#!/usr/bin/env bash
# Copies the small outputs of a finished study (scripts/pipeline.sh) into the
# work tree, so they can be committed, and rebuilds its report there:
#   scripts/collect_study.sh STUDY_DIR RESULTS_DIR [PIPELINE_LOG]
# e.g. scripts/collect_study.sh ~/.cache/nmc/study2/paper results/paper \
#        ~/.cache/nmc/study2/pipeline.log
# Copied: training and evaluation reports, Table 1 (every episode's values,
# not the traces), RL histories, Fig. 3, dataset statistics, CODE_VERSION
# (from the study's parent directory) and the stage times of the log. Added:
# the paired NMC - PACMAN comparison of every further RL seed. Checkpoints
# are not copied (`nmc models ship` strips and ships the ones that matter).
# RESULTS_DIR is rebuilt in a temporary directory and swapped in at the end,
# so a failure leaves the old one as it was. TITLE= sets the report's title.
set -euo pipefail

cd "$(dirname "$0")/.."
study="${1:?usage: collect_study.sh STUDY_DIR RESULTS_DIR [PIPELINE_LOG]}"
dest="${2:?usage: collect_study.sh STUDY_DIR RESULTS_DIR [PIPELINE_LOG]}"
log="${3:-}"
nmc="${NMC:-./build/release/apps/nmc/nmc}"
[ -x "$nmc" ] || { echo "collect_study: build first (scripts/bootstrap.sh build)" >&2; exit 2; }
for f in eval/table1.json eval/compare.json fig3/fig3.json stats.txt; do
  [ -f "$study/$f" ] || { echo "collect_study: $study/$f missing: is the study finished?" >&2; exit 2; }
done

tmp="$(mktemp -d "$(dirname "$dest")/.collect.XXXXXX")"
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/eval" "$tmp/rl" "$tmp/fig3"
cp "$study/stats.txt" "$tmp/"
[ ! -f "$(dirname "$study")/CODE_VERSION" ] || cp "$(dirname "$study")/CODE_VERSION" "$tmp/"
for m in cnn vqa master subpolicies pacman; do
  cp "$study/$m.ckpt.json" "$tmp/${m}_train.json"
done
cp "$study/vqa_eval.json" "$study/vqa_eval.txt" "$tmp/"
cp "$study/master.ckpt.eval.json" "$tmp/master_eval.json"
cp "$study"/eval_subpolicies*.json "$tmp/"
cp "$study"/eval/table1.txt "$study"/eval/compare.* "$tmp/eval/"
python3 scripts/table1_io.py copy "$study/eval/table1.json" "$tmp/eval/table1.json"  # with its episodes sidecar
cp "$study"/rl/*.ckpt.json "$study"/rl/*.history.json "$tmp/rl/"
cp "$study"/fig3/* "$tmp/fig3/"
if [ -n "$log" ]; then
  # The progress bars' final lines: one per training run and evaluation.
  tr '\r' '\n' < "$log" | grep -E '\] [0-9]+/[0-9]+ .* took ' | sed 's/^.*\x1b\[K//' \
    > "$tmp/stage_times.txt" || true
  grep -E '^pipeline: done' "$log" >> "$tmp/stage_times.txt" || true
fi
# The paired comparison for every further seed (the pipeline compares seed 1).
for seed in 2 3 4 5 6 7 8 9; do
  label_a="NMC (BC+A3C) seed $seed"
  grep -q "\"$label_a\"" "$study/eval/table1.json" || continue
  "$nmc" eval compare --table "$study/eval/table1.json" --a "$label_a" \
    --b "PACMAN (BC+REINFORCE) seed $seed" --json "$tmp/eval/compare_seed$seed.json" \
    > "$tmp/eval/compare_seed$seed.txt"
done
# Every RL run's budget (env steps, updates), rate and rollout, and Table 1's
# T-50 breakdown of where episodes end and how their subgoal calls end.
python3 scripts/rl_runs_table.py "$study/rl" > "$tmp/rl_runs.md"
python3 scripts/call_breakdown.py "$study/eval/table1.json" --k 50 > "$tmp/eval/call_breakdown.md"
"$nmc" report "$study" --out "$tmp/report" --title "${TITLE:-NMC study (paper preset)}" > /dev/null

rm -rf "$dest.old"
[ ! -e "$dest" ] || mv "$dest" "$dest.old"
mv "$tmp" "$dest"
rm -rf "$dest.old"
trap - EXIT
echo "collect_study: $study -> $dest ($(du -sh "$dest" | cut -f1))"
