#!/usr/bin/env bash
# Builds the libFuzzer targets (preset fuzz: clang-14, ASan + UBSan) and
# runs each for SECONDS (default 60), then prints executions, executions per
# second and crashes per target as JSON lines and a summary.
#   scripts/fuzz.sh [SECONDS]            every target
#   FUZZ_TARGETS="fuzz_house fuzz_trace" scripts/fuzz.sh 600
# Seed corpora are made on the fly by the project's own writers (a tiny
# dataset built by the release nmc binary, and each target's
# NMC_FUZZ_WRITE_SEEDS mode), not stored in the repository. Work files go
# to ${FUZZ_WORK:-/tmp/nmc_fuzz}; crashes to $FUZZ_WORK/crashes/<target>/.
set -euo pipefail
cd "$(dirname "$0")/.."
root="$PWD"
seconds="${1:-60}"
work="${FUZZ_WORK:-/tmp/nmc_fuzz}"
targets="${FUZZ_TARGETS:-fuzz_house fuzz_dataset_json fuzz_questions_json fuzz_plans_json fuzz_vocab_json fuzz_paths_bin fuzz_checkpoint fuzz_trace fuzz_table fuzz_manifest fuzz_config}"

need=()
for p in clang-14 libfuzzer-14-dev; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || need+=("$p")
done
if [ ${#need[@]} -gt 0 ]; then
  sudo=""; [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${need[@]}"
fi

[ -x build/release/apps/nmc/nmc ] || scripts/bootstrap.sh build
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz --target fuzz_all

mkdir -p "$work"
export NMC_FUZZ_DATASET="$work/tiny"
export NMC_FUZZ_SCRATCH="$work/scratch"
mkdir -p "$NMC_FUZZ_SCRATCH"
if [ ! -f "$NMC_FUZZ_DATASET/dataset.json" ]; then
  OMP_WAIT_POLICY=PASSIVE build/release/apps/nmc/nmc data build --preset tiny --out "$NMC_FUZZ_DATASET" \
    --set train_houses=2 val_houses=1 test_houses=1 max_questions_per_house=2 >/dev/null
fi
export ASAN_OPTIONS="detect_leaks=1:allocator_may_return_null=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
export LSAN_OPTIONS="suppressions=$root/scripts/sanitizers/lsan.supp:print_suppressions=0"
export OMP_NUM_THREADS=1

total_crashes=0
for t in $targets; do
  bin="build/fuzz/fuzz/$t"
  corpus="$work/corpus/$t"
  crashes="$work/crashes/$t"
  rm -rf "$corpus.seeds"
  mkdir -p "$corpus" "$crashes"
  NMC_FUZZ_WRITE_SEEDS="$corpus.seeds" "$bin" >/dev/null 2>&1 || true
  cp -n "$corpus.seeds"/* "$corpus"/ 2>/dev/null || true
  # Regression inputs kept in the repository (minimised crashes, fixed).
  [ -d "fuzz/regressions/$t" ] && cp -n fuzz/regressions/$t/* "$corpus"/ 2>/dev/null || true
  log="$work/$t.log"
  set +e
  "$bin" "$corpus" -max_total_time="$seconds" -rss_limit_mb=4096 -malloc_limit_mb=2048 \
    -max_len=65536 -timeout=20 -artifact_prefix="$crashes/" -print_final_stats=1 >"$log" 2>&1
  rc=$?
  set -e
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo 0)
  rate=$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo 0)
  found=$(find "$crashes" -type f | wc -l)
  total_crashes=$((total_crashes + found))
  echo "{\"target\": \"$t\", \"seconds\": $seconds, \"executions\": ${execs:-0}, \"exec_per_s\": ${rate:-0}, \"crashes\": $found, \"exit\": $rc, \"corpus\": $(ls "$corpus" | wc -l)}"
  if [ "$found" -gt 0 ] || [ "$rc" -ne 0 ]; then
    grep -m 5 -E "ERROR|SUMMARY|runtime error|deadly|uncaught" "$log" >&2 || true
  fi
done
rm -rf "$NMC_FUZZ_SCRATCH"
echo "fuzz: $total_crashes crash(es) in total; logs and artefacts in $work"
[ "$total_crashes" -eq 0 ]
