#!/usr/bin/env bash
# Flag validation of every command group (ctest: cli.flags): bad values
# fail at parse time or before any work, exit non-zero, name the flag or
# setting, and leave nothing behind.   apps/nmc/cli_test.sh path/to/nmc
set -uo pipefail
nmc="$1"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0

. "$(dirname "$0")/cli_test_lib.sh"

# bare commands list what there is (and --help exits 0)
expect_error "demo"
expect_error "rl" train
"$nmc" --help > /dev/null 2>&1 || { echo "FAIL: nmc --help exits non-zero"; fails=$((fails + 1)); }
grep -qE '^nmc [0-9]+\.[0-9]+\.[0-9]+$' <<<"$("$nmc" --version 2>&1)" ||
  { echo "FAIL: nmc --version: $("$nmc" --version 2>&1 | head -c 200)"; fails=$((fails + 1)); }
# house
expect_error "--size" house render --size 0
expect_error "--size" house render --size 100000
expect_error "--pixels-per-m" house map --pixels-per-m 0 --out "$tmp/m.png"
expect_error "--seed" house generate --seed -1 --out "$tmp/h.json"
expect_error "--count" house generate --count 0 --out "$tmp/hs"
expect_error "--steps" house tour --steps 0 --out "$tmp/tour"
expect_error "agent.image_size" house render --set agent.image_size=1e400
expect_error "agent.image_size" house render --set agent.image_size=4294967360
expect_error "generator.wall_height_m" house generate --set generator.wall_height_m=-1 --out "$tmp/h.json"
# writing never replaces a directory or a device
mkdir -p "$tmp/a_dir"
expect_error "not a regular file" house map --out "$tmp/a_dir"
expect_error "not a regular file" house map --out /dev/null
[ -d "$tmp/a_dir" ] || { echo "FAIL: a_dir was replaced"; fails=$((fails + 1)); }
# bench
expect_error "--batch" bench render --batch 0
expect_error "--seconds" bench render --seconds 0
expect_error "--resets" bench memory --resets 0
# data: checked before the build starts
expect_error "--out" data build --preset tiny --out /proc/nmc_no_such/dir
expect_error "planner.max_expansions" data build --preset tiny --out "$tmp/d" --set planner.max_expansions=1
expect_error "max_questions_per_house" data build --preset tiny --out "$tmp/d" --set max_questions_per_house=4294967297
expect_error "num_threads" data build --preset tiny --out "$tmp/d" --set num_threads=100000
[ -e "$tmp/d/dataset.json" ] && { echo "FAIL: a refused build wrote a dataset"; fails=$((fails + 1)); }
# train: the output is checked before the dataset is even read
expect_error "--out" train cnn --data "$tmp/none" --out /dev/null
expect_error "--out" train vqa --data "$tmp/none" --out "$tmp/a_dir"
expect_error "--out" train bc --model master --data "$tmp/none" --out /proc/nmc_no_such/m.ckpt
expect_error "--model" train bc --model wizard --data "$tmp/none"
expect_error "--out" train rl --model subpolicies --task exit-room --data "$tmp/none" --out /dev/null
# one bad value per settings section, named with its section
expect_error "target.near_m" data build --preset tiny --out "$tmp/d" --set target.near_m=5
expect_error "agent.fov_deg" data build --preset tiny --out "$tmp/d" --set agent.fov_deg=0
expect_error "cnn.kernel" train cnn --data "$tmp/none" --out "$tmp/c.ckpt" --set cnn.kernel=99
expect_error "lr" train cnn --data "$tmp/none" --out "$tmp/c.ckpt" --set lr=0
expect_error "frames" train vqa --data "$tmp/none" --out "$tmp/v.ckpt" --set frames=0
expect_error "policy.hidden" train bc --model master --data "$tmp/none" --out "$tmp/m.ckpt" --set policy.hidden=0
expect_error "policy.master_question.layers" train bc --model master --data "$tmp/none" --out "$tmp/m.ckpt" --set policy.master_question.layers=9
expect_error "optimizer" train bc --model pacman --data "$tmp/none" --out "$tmp/p.ckpt" --set optimizer=sgd
expect_error "gamma" train rl --model master --data "$tmp/none" --out "$tmp/r.ckpt" --set gamma=2
expect_error "rewards.success" train rl --model master --data "$tmp/none" --out "$tmp/r.ckpt" --set rewards.success=-1
expect_error "curriculum.window" train rl --model master --data "$tmp/none" --out "$tmp/r.ckpt" --set curriculum.window=0
expect_error "warm_start" eval eqa --data "$tmp/none" --model nmc --set warm_start=sideways
expect_error "rewards.collision" eval subpolicies --data "$tmp/none" --set rewards.collision=-2
expect_error "RlConfig" settings show RlConfg
# eval
expect_error "--threads" eval eqa --data "$tmp/none" --model nmc --threads 0
expect_error "--threads" eval eqa --data "$tmp/none" --model nmc --threads 100000
expect_error "--split" eval eqa --data "$tmp/none" --model nmc --split holdout
expect_error "dataset.json" eval eqa --data "$tmp/none" --model oracle
expect_error "manifest.json" eval eqa --data "$tmp/none" --model nmc --models "$tmp/none"
# ask, episode
expect_error "--top" ask --top 0
expect_error "--k" episode render --question 1 --k 20
expect_error "question" ask --models "$tmp/none"
expect_error "manifest.json" ask "what color is the sofa?" --models "$tmp/none"
expect_error "--k" ask "what color is the sofa?" --k 20
# ask's two modes refuse each other's flags rather than ignoring them.
expect_error "--agent excludes --data" ask "what color is the sofa?" --data "$tmp/none" --agent nmc
expect_error "--k excludes --data" ask "what color is the sofa?" --data "$tmp/none" --k 10
expect_error "--top requires --data" ask "what color is the sofa?" --top 3
expect_error "--question-id excludes --poses" ask "q" --data "$tmp/none" --question-id 1 --poses "1,2,0"
expect_error "excludes" ask "what color is the sofa?" --question "what color is the bed?"
# demo, report, models, compare
expect_error "--questions" demo --questions 0 --out "$tmp/demo"
expect_error "manifest.json" demo --models "$tmp/none" --out "$tmp/demo"
expect_error "--out" demo --out /dev/null
expect_error "table1.json" report "$tmp/none" --out "$tmp/report"
expect_error "dataset.json" models ship --study "$tmp/none" --out "$tmp/models"
expect_error "table1.json" eval compare --table "$tmp/none/table1.json" --a x --b y
# groups of ranks (docs/distributed.md): checked before any work or join
expect_error "rank" train bc --data "$tmp/none" --model master --world-size 2 --rank 2 --out "$tmp/b.ckpt"
expect_error "--master-port" train rl --data "$tmp/none" --model master --world-size 2 --master-port 0 --out "$tmp/r.ckpt"
expect_error "--world-size" eval eqa --data "$tmp/none" --model random --world-size 0 --out "$tmp/e"
WORLD_SIZE=two expect_error "WORLD_SIZE" train cnn --data "$tmp/none" --out "$tmp/c.ckpt"
NMC_DIST_SILENT_S=1 WORLD_SIZE=2 expect_error "silent_s" train vqa --data "$tmp/none" --out "$tmp/v.ckpt"
expect_error "command" launch -n 2
expect_error "--master-port" launch -n 2 --nodes 2 -- train bc
expect_error "--node-rank" launch -n 2 --nodes 2 --node-rank 2 --master-port 29500 -- train bc
expect_error "--ranks" launch -n 0 -- train bc
expect_error "group of 2 or more" bench allreduce
expect_error "bc.policy.hidden" train dagger --data "$tmp/none" --init "$tmp/i.ckpt" --out "$tmp/d.ckpt" --set bc.policy.hidden=512
WORLD_SIZE=2 expect_error "runs in one process" train dagger --data "$tmp/none" --init "$tmp/i.ckpt" --out "$tmp/d.ckpt"
# group flags: every given value is checked, -1 included; launch's port and grace too
expect_error "--world-size" train cnn --data "$tmp/none" --out "$tmp/c.ckpt" --world-size 100000000
expect_error "--world-size" train cnn --data "$tmp/none" --out "$tmp/c.ckpt" --world-size -1
expect_error "--rank" train cnn --data "$tmp/none" --out "$tmp/c.ckpt" --rank -1
expect_error "--master-port" eval eqa --data "$tmp/none" --model random --master-port -1
expect_error "--master-port" launch -n 2 --master-port 70000 -- train bc
expect_error "--grace" launch -n 2 --grace nan -- train bc
# A failed rank's own children end with it, and so do the other ranks'
# (each rank leads a process group): rank 1 exits 3 leaving a sleep behind.
"$nmc" launch -n 2 --grace 1 -- bash -c 'sleep 300 & echo $! > "'"$tmp"'/child.$RANK"; [ "$RANK" = 1 ] && exit 3; wait' \
  > /dev/null 2>&1 && { echo "FAIL: launch exited 0 after a rank failed"; fails=$((fails + 1)); }
for r in 0 1; do
  child=$(cat "$tmp/child.$r" 2> /dev/null)
  state=$(sed -n 's/^State:[[:space:]]*\([A-Z]\).*/\1/p' "/proc/$child/status" 2> /dev/null)
  if [ -z "$child" ] || { [ -n "$state" ] && [ "$state" != Z ]; }; then
    echo "FAIL: rank $r's child '$child' still runs (state $state) after nmc launch returned"; fails=$((fails + 1))
    [ -n "$child" ] && kill -9 "$child" 2> /dev/null
  fi
done
expect_error "--question-id" ask "what color is the sofa?" --data "$tmp/none" --question-id -1
expect_error "--question" episode render --traces "$tmp/none.json" --data "$tmp/none" --question -1
expect_error "--out" eval eqa --data "$tmp/none" --model random --out ""
expect_error "--out" eval subpolicies --data "$tmp/none" --out ""
expect_error "--out" train cnn --data "$tmp/none" --out ""
# eval subpolicies' label names a traces file beside the random agent's and
# the expert's: a path, another spelling or theirs is refused before any work.
expect_error "--label" eval subpolicies --data "$tmp/none" --label "a/b"
expect_error "--label" eval subpolicies --data "$tmp/none" --label random
expect_error "--label" eval subpolicies --data "$tmp/none" --label "RL"

# --print-config prints the resolved settings and reads no input (the data
# directory does not exist); a bad --set is still refused.
for cmdline in "train cnn --set steps=7" "train vqa --set epochs=7" "train bc --model pacman --set epochs=7" \
               "train rl --model pacman --set env_steps=7"; do
  # shellcheck disable=SC2086
  if ! printed=$("$nmc" $cmdline --data "$tmp/none" --print-config 2>&1) ||
     ! python3 -c 'import json, sys; c = json.loads(sys.argv[1]); assert 7 in c.values(), c' "$printed"; then
    echo "FAIL: $cmdline --print-config: $(head -c 300 <<<"$printed")"; fails=$((fails + 1))
  fi
done
expect_error "no_such_field" train bc --model pacman --data "$tmp/none" --set no_such_field=1 --print-config

left=$(find "$tmp" -name '*.tmp.*' | wc -l)
[ "$left" -eq 0 ] || { echo "FAIL: $left temporary file(s) left behind"; fails=$((fails + 1)); }
if [ "$fails" -gt 0 ]; then
  echo "$fails flag check(s) failed"
  exit 1
fi
echo "all flag checks passed"
