#!/usr/bin/env bash
# The ceiling table of NMC: the same agent with one part made ideal, to tell
# which part holds the result before a costly change.
#   scripts/ceiling.sh DATA OUT [MODELS]
# On DATA's val split (SPLIT=test to report), with the shipped models of
# MODELS (default models/): the trained master or the expert master (DAgger's
# label: the lifted planner path from the agent's pose; it plans on the map),
# each on the trained or the ideal sub-policies (task::IdealAction: they use
# the map too), and the trained agent with 300 actions instead of 100. Rows
# that use the map say so in their names ("[map]").
# Writes OUT/table1.json (nmc eval eqa, rows merged; a row already there is
# not run again, so a killed run resumes) and OUT/ceiling.md
# (scripts/ceiling_table.py).
set -euo pipefail

cd "$(dirname "$0")/.."
data="${1:?usage: scripts/ceiling.sh DATA OUT [MODELS]}"
out="${2:?usage: scripts/ceiling.sh DATA OUT [MODELS]}"
models="${3:-models}"
split="${SPLIT:-val}"
threads="${THREADS:-2}"
nmc="${NMC:-./build/release/apps/nmc/nmc}"
[ -x "$nmc" ] || { echo "ceiling: build first (scripts/bootstrap.sh build)" >&2; exit 2; }
mkdir -p "$out"

has_row() {  # has_row LABEL: the row is in OUT/table1.json
  [ -f "$out/table1.json" ] &&
    python3 -c 'import json,sys; sys.exit(sys.argv[2] not in json.load(open(sys.argv[1]))["rows"])' \
      "$out/table1.json" "$1"
}
row() {  # row LABEL [--set KEY=VALUE ...]
  local label="$1"; shift
  if has_row "$label"; then echo "ceiling: '$label' is in $out/table1.json"; return; fi
  "$nmc" eval eqa --data "$data" --models "$models" --model nmc --split "$split" \
    --threads "$threads" --label "$label" --out "$out" "$@"
}

row "NMC (BC+A3C)"
row "NMC (BC+A3C), ideal sub-policies [map]" --set ideal_subpolicies=true
row "expert master [map], trained sub-policies" --set expert_master=true
row "expert master [map], ideal sub-policies [map]" --set expert_master=true ideal_subpolicies=true
row "NMC (BC+A3C), 300 actions" --set max_actions=300
python3 scripts/ceiling_table.py "$out/table1.json" > "$out/ceiling.md"
echo "ceiling: wrote $out/ceiling.md"
