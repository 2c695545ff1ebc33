#!/usr/bin/env bash
# scripts/beyond.sh (the declarative list of scripts/beyond.py, run by
# scripts/study_driver.py) on the tiny study that pipeline.regression leaves
# (ctest study.beyond, short budgets): the parts that hold every kind of
# job (DAgger, the RL chain and its budgets, the agent-view traces and VQA
# models, the rows that wait for both, the selection on val) run, every row
# reaches Table 1 once, the selection picks a candidate, and a second run
# trains and evaluates nothing (every job is done).
#   scripts/beyond_test.sh NMC STUDY       work in $BEYOND_WORK (default: a temp dir)
set -euo pipefail
cd "$(dirname "$0")/.."
nmc="$(realpath "$1")"
study="$(realpath "$2")"
work="${BEYOND_WORK:-$(mktemp -d /tmp/nmc-beyond.XXXXXX)}"
rm -rf "$work" && mkdir -p "$work"
trap '[ -n "${BEYOND_WORK:-}" ] || rm -rf "$work"' EXIT
fail() { echo "beyond_test: FAIL: $*" >&2; exit 1; }
cat > "$work/nmc" <<SH
#!/usr/bin/env bash
printf '%s\n' "\$*" >> "$work/commands.log"
exec "$nmc" "\$@"
SH
chmod +x "$work/nmc"
short="episodes_per_round=4 epochs_per_iteration=1 iterations=1"
export STEPS="dagger_sub dagger_rl agent_view select" NMC="$work/nmc" DAGGER_SETS="$short" PACMAN_DAGGER_SETS="$short" MASTER_DAGGER_SETS="$short" \
  RL_STEPS=300 MASTER_RL_STEPS=500 RL_SEEDS=1 VQA_EPOCHS=1 OMP_WAIT_POLICY=PASSIVE
scripts/beyond.sh "$study" "$work/beyond" > "$work/run1.log" 2>&1 || { tail -20 "$work/run1.log"; fail "beyond.sh"; }
python3 - "$work/beyond" <<'PY' || fail "the study's outputs"
import json, sys
out = sys.argv[1]
rows = json.load(open(f"{out}/eval/table1.json"))["rows"]
want = ["NMC (BC+DAgger sub-policies)", "NMC (BC+DAgger+A3C)", "PACMAN (BC+DAgger+REINFORCE)",
        "NMC (BC+A3C) + agent-view VQA", "oracle + agent-view VQA (agents only)",
        "NMC (BC+DAgger+A3C) + agent-view VQA", "PACMAN (BC+DAgger+REINFORCE) + agent-view VQA"]
missing = [r for r in want if r not in rows]
assert not missing, f"rows missing from Table 1: {missing}"
labels = [l.split("\t")[0] for l in open(f"{out}/eval/rows.tsv")]
assert len(labels) == len(set(labels)), "a row registered twice in rows.tsv"
best = json.load(open(f"{out}/best.json"))
cands = [l.split("\t")[0] for l in open(f"{out}/eval_val/candidates.tsv")]
assert best["label"] in cands and not any(c.startswith(("random", "oracle")) for c in cands), best["label"]
val = json.load(open(f"{out}/eval_val/table1.json"))
assert val["split"] == "val" and set(cands) <= set(val["rows"]), "candidates not all run on val"
PY
: > "$work/commands.log"
scripts/beyond.sh "$study" "$work/beyond" > "$work/run2.log" 2>&1 || { tail -20 "$work/run2.log"; fail "beyond.sh, again"; }
if grep -v "^eval compare " "$work/commands.log"; then fail "the second run ran the commands above (every job was done)"; fi
echo "beyond_test: $(wc -l < "$work/beyond/eval/rows.tsv") rows, best on val: $(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["label"])' "$work/beyond/best.json"); a second run only compares"
