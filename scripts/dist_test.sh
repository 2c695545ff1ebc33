#!/usr/bin/env bash
# The group tests on loopback (ctest dist.loopback; docs/distributed.md):
#   1. BC with 2 ranks equals 1 process with the combined batch, to 1e-5
#      over every tensor, after at least 100 updates (dropout off); CNN and
#      VQA training run on 2 ranks;
#   2. eval eqa and eval subpolicies sharded over 2 ranks equal 1 process,
#      episode for episode (Table 1 and every trace);
#   3. a rank of a 2-rank RL run killed mid-run: the other stops within 60 s
#      naming it, nmc launch exits non-zero, and a relaunch resumes from the
#      last checkpoint on every rank and finishes;
#   4. a frozen rank is named by the others;
#   5. ranks with other settings stop before the first collective, naming
#      the field.
#   scripts/dist_test.sh [NMC]      work in $DIST_WORK (default: a temp dir)
set -euo pipefail
cd "$(dirname "$0")/.."
nmc="$(realpath "${1:-${NMC:-build/release/apps/nmc/nmc}}")"
work="${DIST_WORK:-$(mktemp -d /tmp/nmc-dist.XXXXXX)}"
rm -rf "$work" && mkdir -p "$work"
trap '[ -n "${DIST_WORK:-}" ] || rm -rf "$work"' EXIT
export OMP_WAIT_POLICY=PASSIVE
fail() { echo "dist_test: FAIL: $*" >&2; exit 1; }
log() { echo "dist_test: $*"; }

data="$work/data"
"$nmc" data build --preset tiny --out "$data" > "$work/data.log" 2>&1
"$nmc" train cnn --data "$data" --out "$work/cnn.ckpt" --set steps=20 > "$work/cnn.log" 2>&1
"$nmc" train vqa --data "$data" --cnn "$work/cnn.ckpt" --out "$work/vqa.ckpt" --set epochs=1 > "$work/vqa.log" 2>&1

# 1. BC: 2 ranks x half of every batch against 1 process.
# On the tiny data a batch of 8 makes 19 sub-policy and 40 master updates an
# epoch: 6 and 3 epochs give 100-120 updates. (Float sums in another order
# drift apart under Adam as training goes on: 480 master updates differ by
# 1.2e-5.)
bc=(train bc --data "$data" --cnn "$work/cnn.ckpt" --set batch=8 threads=1 policy.image_dropout=0)
for model in subpolicies master; do
  epochs=6
  [ "$model" = master ] && epochs=3
  "$nmc" "${bc[@]}" epochs=$epochs --model "$model" --out "$work/bc1/$model.ckpt" > "$work/bc1_$model.log" 2>&1
  "$nmc" launch -n 2 -- "${bc[@]}" epochs=$epochs --model "$model" --out "$work/bc2/$model.ckpt" \
    > "$work/bc2_$model.log" 2>&1 ||
    { tail -20 "$work/bc2_$model.log"; fail "2-rank BC of $model"; }
  updates=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['updates'])" "$work/bc2/$model.ckpt.json")
  [ "$updates" -ge 100 ] || fail "BC $model made $updates updates (the target is at least 100)"
done
diff=$(python3 scripts/crashcheck.py --max-diff "$work/bc1" "$work/bc2")
log "BC, 2 ranks vs 1 process: largest parameter difference $diff"
python3 -c "import sys; sys.exit(0 if float(sys.argv[1]) <= 1e-5 else 1)" "$diff" ||
  fail "BC parameters differ by $diff (> 1e-5)"

# 1b. CNN and VQA in a group train and write what one process writes (their
#     dropout masks are each rank's own and the CNN's BatchNorm normalises
#     each rank's share, so they are close to a single process, not equal).
"$nmc" launch -n 2 -- train cnn --data "$data" --out "$work/group/cnn.ckpt" --set steps=10 threads=1 \
  > "$work/cnn2.log" 2>&1 || { tail -20 "$work/cnn2.log"; fail "2-rank CNN training"; }
"$nmc" launch -n 2 -- train vqa --data "$data" --cnn "$work/cnn.ckpt" --out "$work/group/vqa.ckpt" \
  --set epochs=2 threads=1 > "$work/vqa2.log" 2>&1 || { tail -20 "$work/vqa2.log"; fail "2-rank VQA training"; }
python3 scripts/crashcheck.py "$work/group" > /dev/null || fail "the group's CNN or VQA files are damaged"
for f in cnn.ckpt cnn.ckpt.json cnn.ckpt.predictions.png vqa.ckpt vqa.ckpt.last vqa.ckpt.json; do
  [ -f "$work/group/$f" ] || fail "2-rank training wrote no $f"
done
log "CNN and VQA trained on 2 ranks"

# 2. Sharded evaluation: Table 1 and the traces equal a single process's.
"$nmc" train bc --data "$data" --cnn "$work/cnn.ckpt" --model pacman --out "$work/bc1/pacman.ckpt" \
  --set epochs=1 threads=1 > "$work/pacman.log" 2>&1
eqa=(eval eqa --data "$data" --cnn "$work/cnn.ckpt" --vqa "$work/vqa.ckpt" --master "$work/bc1/master.ckpt"
     --subpolicies "$work/bc1/subpolicies.ckpt" --pacman "$work/bc1/pacman.ckpt" --threads 1
     --set batch=8 --model nmc pacman random oracle)
"$nmc" "${eqa[@]}" --out "$work/eval1" > "$work/eval1.log" 2>&1
"$nmc" launch -n 2 -- "${eqa[@]}" --out "$work/eval2" > "$work/eval2.log" 2>&1 ||
  { tail -20 "$work/eval2.log"; fail "2-rank eval eqa"; }
sub=(eval subpolicies --data "$data" --cnn "$work/cnn.ckpt" --subpolicies "$work/bc1/subpolicies.ckpt"
     --threads 1 --set batch=8)
"$nmc" "${sub[@]}" --out "$work/eval1/sub.json" --traces "$work/eval1" > "$work/sub1.log" 2>&1
"$nmc" launch -n 2 -- "${sub[@]}" --out "$work/eval2/sub.json" --traces "$work/eval2" > "$work/sub2.log" 2>&1 ||
  { tail -20 "$work/sub2.log"; fail "2-rank eval subpolicies"; }
# Every action, pose, stop, answer and metric is compared exactly; answer
# probabilities to 1e-6 relative: rank 0 computes the CNN features of other
# ranks' answer frames in another batch than a single process (which had
# most of them cached from navigation), and the CNN's sums then round
# differently (seen: 1 probability of 21 episodes, by 4e-9).
python3 - "$work/eval1" "$work/eval2" <<'EOF' || fail "sharded evaluation differs from one process"
import json, math, os, re, sys
a, b = sys.argv[1:]
timing = re.compile(r"^(seconds|.*_s)$")
near = [0]
def same(x, y, where):
    if isinstance(x, dict):
        kx = {k for k in x if not timing.match(k)}
        ky = {k for k in y if not timing.match(k)}
        return kx == ky and all(same(x[k], y[k], where + "." + k) for k in kx)
    if isinstance(x, list):
        return isinstance(y, list) and len(x) == len(y) and all(same(p, q, where) for p, q in zip(x, y))
    if isinstance(x, float) and isinstance(y, float) and x != y:
        near[0] += 1
        return math.isclose(x, y, rel_tol=1e-6, abs_tol=1e-12)
    if x != y:
        print(f"dist_test: {where}: {x!r} != {y!r}")
    return x == y
files = sorted(f for f in os.listdir(a) if f.endswith(".json"))
episodes = 0
for f in files:
    ja = json.load(open(os.path.join(a, f)))
    jb = json.load(open(os.path.join(b, f)))
    if f.startswith("traces_"):
        episodes += len(ja["traces"])
    if not same(ja, jb, f):
        sys.exit(f"dist_test: {f} differs between 1 process and 2 ranks")
print(f"dist_test: sharded evaluation equals one process: {len(files)} files, {episodes} traced episodes "
      f"({near[0]} floats equal to 1e-6 only)")
EOF

# 3. A rank killed mid-run; the relaunch resumes.
rl_run() {  # OUT: a 2-rank sub-policy RL run's arguments
  rl=(train rl --data "$data" --cnn "$work/cnn.ckpt" --model subpolicies --task exit-room
      --init "$work/bc1/subpolicies.ckpt" --out "$1"
      --set env_steps=6000 episodes_per_update=8 checkpoint_every=1 eval_every=0 threads=1)
}
rl_run "$work/rl/sub.ckpt"
# LAUNCHER CHECKPOINT: rank 1's pid once the run has written CHECKPOINT.
rank1_once_checkpointed() {
  for _ in $(seq 600); do [ -f "$2" ] && break; sleep 0.1; done
  [ -f "$2" ] || { kill "$1"; fail "no RL checkpoint $2 appeared"; }
  sleep 1
  local status p
  for status in /proc/[0-9]*/status; do  # the launcher's children (no procps needed)
    grep -qx "PPid:[[:space:]]*$1" "$status" 2>/dev/null || continue
    p=${status#/proc/}
    p=${p%/status}
    if tr '\0' '\n' < /proc/$p/environ | grep -qx RANK=1; then echo "$p"; return; fi
  done
  fail "rank 1's process not found"
}
"$nmc" launch -n 2 -- "${rl[@]}" > "$work/rl_killed.log" 2>&1 &
launcher=$!
victim=$(rank1_once_checkpointed $launcher "$work/rl/sub.ckpt.last") || fail "no rank 1 to kill"
t0=$(date +%s)
kill -9 "$victim"
rc=0
wait $launcher || rc=$?
t1=$(date +%s)
[ $rc -ne 0 ] || fail "nmc launch exited 0 after a rank was killed"
grep -q "rank 1 (pid $victim) was killed by signal 9" "$work/rl_killed.log" || fail "launch did not name rank 1"
grep -q "stopped answering: rank 1" "$work/rl_killed.log" ||
  { tail -5 "$work/rl_killed.log"; fail "rank 0 did not name rank 1"; }
[ $((t1 - t0)) -le 60 ] || fail "the group took $((t1 - t0)) s to stop (the target is 60)"
log "killed rank 1: rank 0 named it and nmc launch exited $rc after $((t1 - t0)) s"
"$nmc" launch -n 2 -- "${rl[@]}" > "$work/rl_resumed.log" 2>&1 ||
  { tail -20 "$work/rl_resumed.log"; fail "the relaunch failed"; }
grep -q "resuming .*sub.ckpt.last at update" "$work/rl_resumed.log" || fail "the relaunch did not resume"
python3 - "$work/rl/sub.ckpt.json" <<'EOF' || fail "the resumed run did not finish"
import json, sys
r = json.load(open(sys.argv[1]))
assert r["env_steps"] >= 6000 and r["world_size"] == 2 and r["effective_batch"] == 16, r
print(f"dist_test: resumed RL run finished: {r['env_steps']} env steps, {r['updates']} updates, 2 ranks")
EOF
# 4. A frozen rank (SIGSTOP: its connections stay open): the others stop
#    when its heartbeat has been still for NMC_DIST_SILENT_S.
rl_run "$work/rl_frozen/sub.ckpt"
NMC_DIST_SILENT_S=5 "$nmc" launch -n 2 --grace 2 -- "${rl[@]}" > "$work/rl_frozen.log" 2>&1 &
launcher=$!
victim=$(rank1_once_checkpointed $launcher "$work/rl_frozen/sub.ckpt.last") || fail "no rank 1 to freeze"
t0=$(date +%s)
kill -STOP "$victim"
rc=0
wait $launcher || rc=$?
t1=$(date +%s)
[ $rc -ne 0 ] || fail "nmc launch exited 0 after a rank froze"
grep -q "rank 1 stopped answering (no heartbeat for 5 s)" "$work/rl_frozen.log" ||
  { tail -5 "$work/rl_frozen.log"; fail "rank 0 did not name the frozen rank 1"; }
[ $((t1 - t0)) -le 60 ] || fail "the group took $((t1 - t0)) s to stop after a rank froze"
log "frozen rank 1: rank 0 named it and nmc launch exited $rc after $((t1 - t0)) s"
# 5. Ranks started with other settings or inputs: each stops before the
#    first collective, naming the field and the rank (Gloo would abort on
#    the other sizes). run_mismatch LABEL FIELD: rank r runs "${args_r[@]}"
#    in folder $dir_r (r = 0, 1); both must exit 2 naming FIELD, and the
#    refused group writes nothing.
run_mismatch() {
  local label=$1 field=$2 port r rc
  port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
  for r in 0 1; do
    local -n args=args_$r dir=dir_$r
    (cd "$dir" && WORLD_SIZE=2 RANK=$r MASTER_ADDR=127.0.0.1 MASTER_PORT=$port NMC_DIST_TIMEOUT_S=60 \
      "$nmc" "${args[@]}") > "$work/mismatch_${label}_$r.log" 2>&1 &
  done
  for r in 0 1; do
    rc=0
    wait -n || rc=$?
    [ $rc -eq 2 ] || { tail -10 "$work"/mismatch_"${label}"_*.log; fail "$label: a rank exited $rc, not 2"; }
  done
  for r in 0 1; do
    grep -q "field '$field'" "$work/mismatch_${label}_$r.log" ||
      { tail -5 "$work/mismatch_${label}_$r.log"; fail "$label: rank $r did not name '$field'"; }
    grep -q "rank $((1 - r)) of 2" "$work/mismatch_${label}_$r.log" ||
      { tail -5 "$work/mismatch_${label}_$r.log"; fail "$label: rank $r did not name rank $((1 - r))"; }
  done
  [ ! -e "$work/mismatch/$label.ckpt" ] || fail "$label: a refused group wrote its output"
  log "ranks with other $label: both stopped naming '$field' and the other rank"
}
mkdir -p "$work/mismatch/rank0" "$work/mismatch/rank1"
dir_0=$work/mismatch/rank0
dir_1=$work/mismatch/rank1
bc_m=(train bc --data "$data" --cnn "$work/cnn.ckpt" --model master --set epochs=1 threads=1)
# a setting that changes the model's size
args_0=("${bc_m[@]}" policy.hidden=64 --out "$work/mismatch/hidden.ckpt")
args_1=("${bc_m[@]}" policy.hidden=96 --out "$work/mismatch/hidden.ckpt")
run_mismatch hidden "--set policy.hidden"
# a setting that changes no size (it would run silently)
args_0=("${bc_m[@]}" lr=0.001 --out "$work/mismatch/lr.ckpt")
args_1=("${bc_m[@]}" lr=0.003 --out "$work/mismatch/lr.ckpt")
run_mismatch lr "--set lr"
# the same path to other bytes: each rank's ./data is its own copy, and
# rank 1's dataset.json is the same data written with other spacing
for r in 0 1; do cp -r "$data" "$work/mismatch/rank$r/data"; done
python3 - "$work/mismatch/rank1/data/dataset.json" << 'PY'
import json, sys
p = sys.argv[1]
text = open(p).read()
json.dump(json.loads(text), open(p, "w"), indent=3)
assert open(p).read() != text
PY
args_0=(train bc --data data --cnn "$work/cnn.ckpt" --model master --set epochs=1 threads=1 --out "$work/mismatch/data.ckpt")
args_1=("${args_0[@]}")
run_mismatch data "checksum of --data data/dataset.json"
# bench allreduce with other model sizes
args_0=(bench allreduce --preset cpu --reps 1)
args_1=(bench allreduce --preset paper --reps 1)
run_mismatch preset "--preset"
log "all passed"
