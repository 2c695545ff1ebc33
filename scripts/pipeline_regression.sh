#!/usr/bin/env bash
# The refactoring guard (docs/architecture.md): runs scripts/pipeline.sh on
# the tiny preset with short training lengths from a fixed seed and compares
# every checkpoint's tensors and every JSON result (Table 1's episodes, the
# traces, the reports without their timings) with the record committed in
# results/regression/pipeline_tiny.json (scripts/pipeline_digest.py).
#   scripts/pipeline_regression.sh            run and check (ctest pipeline.regression)
#   scripts/pipeline_regression.sh --record   run and write the record
# A difference means a change altered what the pipeline computes: either a
# bug, or an intended change of results, which then records anew and says
# so in its commit.
set -euo pipefail
cd "$(dirname "$0")/.."
record=results/regression/pipeline_tiny.json
work="${NMC_REGRESSION_DIR:-$(mktemp -d /tmp/nmc-regression.XXXXXX)}"
mkdir -p "$work"
rm -rf "$work/tiny"  # from nothing: a finished run would resume and compute nothing
trap '[ -n "${NMC_REGRESSION_DIR:-}" ] || rm -rf "$work"' EXIT
export CNN_STEPS=50 VQA_EPOCHS=5 BC_EPOCHS=2 RL_STEPS=2000 MASTER_RL_STEPS=2000 \
  PACMAN_RL_STEPS=2000 RL_SEEDS=1
export OMP_WAIT_POLICY=PASSIVE
# The same kernels on every x86-64 machine with AVX2: oneDNN (LibTorch's
# convolutions), ATen's vectorised kernels and OpenBLAS each pick code by
# the CPU they find, and their sums round differently (a record made on one
# machine type differed on an AMD EPYC Zen 5 in 53 of 74 files; oneDNN's
# choice alone moved Table 1). Pinned, the record holds across CPUs that
# have AVX2; a CPU without it computes other bits.
export DNNL_MAX_CPU_ISA=AVX2 ATEN_CPU_CAPABILITY=avx2 OPENBLAS_CORETYPE=Haswell
echo "pipeline_regression: tiny pipeline in $work/tiny (${NMC:-build/release/apps/nmc/nmc})"
scripts/pipeline.sh tiny "$work/tiny" > "$work/pipeline.log" 2>&1 ||
  { tail -30 "$work/pipeline.log"; echo "pipeline_regression: the pipeline failed" >&2; exit 1; }
# The study's analysis scripts run on what the pipeline wrote.
python3 scripts/call_breakdown.py "$work/tiny/eval/table1.json" "NMC (BC+A3C)" > "$work/breakdown.md"
python3 scripts/rl_runs_table.py "$work/tiny/rl" > "$work/rl_runs.md"
if [ "${1:-}" = "--record" ]; then
  mkdir -p "$(dirname "$record")"
  scripts/pipeline_digest.py record "$work/tiny" > "$record.tmp"
  mv "$record.tmp" "$record"
  echo "pipeline_regression: recorded $(grep -c '"' "$record") lines in $record"
else
  scripts/pipeline_digest.py check "$record" "$work/tiny"
fi
