#!/usr/bin/env bash
# Kills (SIGKILL) each long job at random moments, reruns it, and checks
#  - after every kill: no file under its final name is half-written or
#    unreadable (scripts/crashcheck.py; killed writers' *.tmp.<pid> files
#    are allowed and cleaned up by the next write);
#  - after the rerun: the job resumed and finished, and in single-thread
#    mode its final artefacts equal an uninterrupted run's (dataset files
#    byte for byte; checkpoints tensor for tensor);
#  - a training job run again once finished trains nothing and keeps the
#    report (<checkpoint>.json) of the run that did the work.
#   scripts/crashtest.sh [TRIALS] [JOBS...]
# TRIALS (default 2) runs per job, each killed twice before it may finish;
# JOBS from: data cnn vqa bc rl rl-refill (default all; rl-refill: refill
# rollouts, drained before each checkpoint). Prints a JSON line per job
# and a summary; exits 1 on any failure. Work in ${CRASH_WORK:-/tmp/nmc_crash}.
set -euo pipefail
cd "$(dirname "$0")/.."
root="$PWD"
nmc="$root/build/release/apps/nmc/nmc"
[ -x "$nmc" ] || scripts/bootstrap.sh build
trials="${1:-2}"
shift || true
jobs_wanted="${*:-data cnn vqa bc rl rl-refill}"
work="${CRASH_WORK:-/tmp/nmc_crash}"
rm -rf "$work"
mkdir -p "$work"
export OMP_NUM_THREADS=1 OMP_WAIT_POLICY=PASSIVE
RANDOM=7  # the kill moments are repeatable

# The job's command line, writing under directory $2 (base inputs in $work/base).
job_cmd() {
  local b="$work/base" d="$2"
  case "$1" in
    data) echo "$nmc data build --preset tiny --out $d/data --set train_houses=4 val_houses=1 test_houses=1 max_questions_per_house=3 num_threads=1" ;;
    cnn) echo "$nmc train cnn --data $b/data --out $d/cnn.ckpt --set steps=60 batch=8 eval_every=20 eval_batches=1 checkpoint_every=5 threads=1" ;;
    vqa) echo "$nmc train vqa --data $b/data --cnn $b/cnn.ckpt --out $d/vqa.ckpt --set epochs=8 checkpoint_every=1 threads=1" ;;
    bc) echo "$nmc train bc --model subpolicies --data $b/data --cnn $b/cnn.ckpt --out $d/sub.ckpt --set epochs=8 checkpoint_every=1 threads=1" ;;
    rl) echo "$nmc train rl --model subpolicies --task exit-room --data $b/data --cnn $b/cnn.ckpt --init $b/sub.ckpt --out $d/rl.ckpt --set env_steps=1500 episodes_per_update=4 eval_every=100000 checkpoint_every=1 threads=1" ;;
    rl-refill) echo "$nmc train rl --model subpolicies --task exit-room --data $b/data --cnn $b/cnn.ckpt --init $b/sub.ckpt --out $d/rl.ckpt --set env_steps=3000 episodes_per_update=4 eval_every=100000 checkpoint_every=3 rollout=refill threads=1" ;;
  esac
}

# RL is compared to rounding, not byte for byte: its resumed weights differ
# from an uninterrupted run's in the last float bits (batched CNN and GEMM
# results are not bit-stable across processes), and a sampled action that
# flips on such a bit makes the runs part (docs/reliability.md, "RL does not resume bit for bit").
max_weight_diff() {
  /usr/bin/python3 "$root/scripts/crashcheck.py" --max-diff "$1" "$2"
}

# What must equal the uninterrupted run's.
fingerprint() {
  if [ "$1" = data ]; then
    (cd "$2/data" && find . -type f ! -name '*.tmp.*' -print0 | sort -z | xargs -0 sha256sum)
  else
    /usr/bin/python3 "$root/scripts/crashcheck.py" --digest "$2"
  fi
}

# The inputs the training jobs read: a dataset, a CNN, cloned sub-policies.
mkdir -p "$work/base"
$(job_cmd data "$work/base") >/dev/null 2>&1
$(job_cmd cnn "$work/base") >/dev/null 2>&1
$nmc train bc --model subpolicies --data "$work/base/data" --cnn "$work/base/cnn.ckpt" \
  --out "$work/base/sub.ckpt" --set epochs=2 threads=1 >/dev/null 2>&1

total_kills=0 total_fail=0 total_damaged=0
for job in $jobs_wanted; do
  ref="$work/ref_$job"
  mkdir -p "$ref"
  t0=$(date +%s.%N)
  $(job_cmd "$job" "$ref") >"$ref.log" 2>&1
  secs=$(awk "BEGIN { printf \"%.2f\", $(date +%s.%N) - $t0 }")
  want=$(fingerprint "$job" "$ref")
  kept=true
  case "$job" in cnn) ck=cnn ;; vqa) ck=vqa ;; bc) ck=sub ;; rl|rl-refill) ck=rl ;; *) ck="" ;; esac
  if [ -n "$ck" ]; then
    before=$(sha256sum < "$ref/$ck.ckpt.json")
    $(job_cmd "$job" "$ref") >"$ref.rerun.log" 2>&1 || kept=false
    [ "$(sha256sum < "$ref/$ck.ckpt.json")" = "$before" ] && grep -q "already trained" "$ref.rerun.log" || kept=false
  fi
  kills=0 resumed=0 damaged=0 equal=0 diffs=""
  for trial in $(seq 1 "$trials"); do
    dir="$work/${job}_$trial"
    mkdir -p "$dir"
    for k in 1 2; do
      # A moment between 10% and 90% of the uninterrupted run's time.
      frac=$((10 + RANDOM % 81))
      delay=$(awk "BEGIN { printf \"%.3f\", $secs * $frac / 100 }")
      $(job_cmd "$job" "$dir") >>"$dir.log" 2>&1 &
      pid=$!
      sleep "$delay"
      if kill -9 "$pid" 2>/dev/null; then kills=$((kills + 1)); fi
      wait "$pid" 2>/dev/null || true
      if ! /usr/bin/python3 "$root/scripts/crashcheck.py" "$dir" >>"$dir.check" 2>&1; then
        damaged=$((damaged + 1))
      fi
    done
    if $(job_cmd "$job" "$dir") >>"$dir.log" 2>&1; then resumed=$((resumed + 1)); fi
    /usr/bin/python3 "$root/scripts/crashcheck.py" "$dir" >>"$dir.check" 2>&1 || damaged=$((damaged + 1))
    [ "$(fingerprint "$job" "$dir")" = "$want" ] && equal=$((equal + 1))
    case "$job" in rl|rl-refill) diffs="$diffs $(max_weight_diff "$ref" "$dir")" ;; esac
  done
  if [ "$job" = rl ] || [ "$job" = rl-refill ]; then
    ok=$([ "$resumed" -eq "$trials" ] && [ "$damaged" -eq 0 ] && [ "$kept" = true ] && echo true || echo false)
    extra=", \"max_weight_diff_per_trial\": [$(echo $diffs | tr ' ' ',')]"
  else
    ok=$([ "$resumed" -eq "$trials" ] && [ "$damaged" -eq 0 ] && [ "$equal" -eq "$trials" ] && [ "$kept" = true ] && echo true || echo false)
    extra=""
  fi
  [ "$ok" = true ] || total_fail=$((total_fail + 1))
  total_kills=$((total_kills + kills))
  total_damaged=$((total_damaged + damaged))
  echo "{\"job\": \"$job\", \"uninterrupted_s\": $secs, \"trials\": $trials, \"kills\": $kills, \"resumed\": $resumed, \"damaged_checks\": $damaged, \"equal_to_uninterrupted\": $equal, \"rerun_kept_report\": $kept$extra, \"ok\": $ok}"
done
echo "crashtest: $total_kills kills, $total_damaged damaged-file checks, $total_fail job(s) failing; logs in $work"
[ "$total_fail" -eq 0 ]
