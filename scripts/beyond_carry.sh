#!/usr/bin/env bash
# Carries a scripts/beyond.sh run across machines in git: the finished
# parts' reports, their models slimmed (scripts/slim_checkpoint.py: no
# optimizer state, no DAgger aggregate) and Table 1, so that beyond.sh on a
# fresh machine skips what is done (it skips a training step whose report
# is there and a row already in Table 1) and trains the rest from them.
#   scripts/beyond_carry.sh save OUT DEST      e.g. ~/.cache/nmc/paper/beyond results/paper/beyond
#   scripts/beyond_carry.sh restore DEST OUT
# save copies only finished runs (a checkpoint with its report); restore
# puts them back where beyond.sh wrote them. Neither touches a run in
# flight: a checkpoint without its report stays behind. The rows' flags
# (eval/rows.tsv) name this machine's paths, so they stay too: beyond.sh
# writes them again as it skips the rows. A DEST that keeps its checkpoints
# in git history (ckpt/ARCHIVED.json, scripts/ckpt_archive.py) is restored
# from there.
set -euo pipefail
cd "$(dirname "$0")/.."
mode="${1:?usage: scripts/beyond_carry.sh save OUT DEST | restore DEST OUT}"
from="${2:?}"
to="${3:?}"
case "$mode" in
  save)
    mkdir -p "$to/ckpt/rl" "$to/eval" "$to/eval_val"
    (cd "$from" && find . -name '*.ckpt.json' -not -path './agent_view_*') | while read -r rep; do
      ck="${rep%.json}"
      [ -f "$from/$ck" ] || continue
      mkdir -p "$(dirname "$to/ckpt/$ck")"
      cp "$from/$rep" "$to/ckpt/$rep"
      if [ ! -f "$to/ckpt/$ck" ] || [ "$from/$ck" -nt "$to/ckpt/$ck" ]; then
        python3 scripts/slim_checkpoint.py "$from/$ck" "$to/ckpt/$ck" > /dev/null
      fi
    done
    for f in eval/table1.json eval_val/table1.json; do
      [ -f "$from/$f" ] && python3 scripts/table1_io.py copy "$from/$f" "$to/$f"
    done
    for f in eval/table1.md \
             best.json eval_subpolicies_dagger.json vqa_agent_view_eval.json vqa_agent_view_eval.txt \
             vqa_agent_view_agents_only_eval.json vqa_agent_view_agents_only_eval.txt; do
      [ -f "$from/$f" ] && cp "$from/$f" "$to/$f"
    done
    for f in "$from"/eval/compare_*; do [ -f "$f" ] && cp "$f" "$to/eval/"; done
    echo "beyond_carry: $from -> $to ($(du -sh "$to" | cut -f1))"
    ;;
  restore)
    mkdir -p "$to"
    (cd "$from/ckpt" && find . -name '*.ckpt.json') | while read -r rep; do
      ck="${rep%.json}"
      mkdir -p "$(dirname "$to/$ck")"
      if [ ! -f "$to/$rep" ]; then
        # A checkpoint kept in git history (ckpt/ARCHIVED.json) comes from there.
        if [ -f "$from/ckpt/$ck" ]; then cp "$from/ckpt/$ck" "$to/$ck"; fi
        cp "$from/ckpt/$rep" "$to/$rep"
      fi
    done
    [ ! -f "$from/ckpt/ARCHIVED.json" ] || python3 scripts/ckpt_archive.py restore "$from/ckpt" "$to"
    for f in eval/table1.json eval_val/table1.json; do
      if [ -f "$from/$f" ] && [ ! -f "$to/$f" ]; then python3 scripts/table1_io.py copy "$from/$f" "$to/$f"; fi
    done
    for f in eval_subpolicies_dagger.json vqa_agent_view_eval.json vqa_agent_view_agents_only_eval.json; do
      if [ -f "$from/$f" ] && [ ! -f "$to/$f" ]; then mkdir -p "$(dirname "$to/$f")"; cp "$from/$f" "$to/$f"; fi
    done
    echo "beyond_carry: $from -> $to"
    ;;
  *) echo "beyond_carry: unknown mode '$mode' (save | restore)" >&2; exit 2 ;;
esac
