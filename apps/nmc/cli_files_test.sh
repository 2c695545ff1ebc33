#!/usr/bin/env bash
# The file rules of docs/reliability.md across commands (ctest: cli.files):
# no output is an input, a second run on one output is refused, a failed
# `models ship` leaves the old models as they were, and seeds are range-
# checked alike everywhere.   apps/nmc/cli_files_test.sh path/to/nmc SOURCE_DIR
set -uo pipefail
nmc="$1"
src="$2"
tmp=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null; rm -rf "$tmp"' EXIT
fails=0

. "$(dirname "$0")/cli_test_lib.sh"
unchanged() {  # unchanged FILE SUM
  [ "$(md5sum < "$1")" = "$2" ] || { echo "FAIL: $1 was changed"; fails=$((fails + 1)); }
}

# An output that is one of the inputs: by name, by another spelling, through
# a link, or as a file the checkpoint comes with.
echo "a CNN" > "$tmp/x.ckpt"
sum=$(md5sum < "$tmp/x.ckpt")
ln -s x.ckpt "$tmp/link.ckpt"
expect_error "same file as --cnn" train rl --model subpolicies --task exit-room --data "$tmp/none" --cnn "$tmp/x.ckpt" --out "$tmp/x.ckpt"
expect_error "same file as --cnn" train rl --model subpolicies --task exit-room --data "$tmp/none" --cnn "$tmp/x.ckpt" --out "$tmp/./x.ckpt"
expect_error "same file as --cnn" train bc --model master --data "$tmp/none" --cnn "$tmp/link.ckpt" --out "$tmp/x.ckpt"
expect_error "same file as --cnn" train vqa --data "$tmp/none" --cnn "$tmp/x.ckpt" --out "$tmp/x.ckpt"
expect_error "same file as --init" train rl --model subpolicies --task exit-room --data "$tmp/none" --init "$tmp/x.ckpt" --out "$tmp/x.ckpt"
expect_error "same file as --vqa" train rl --model pacman --data "$tmp/none" --vqa "$tmp/x.ckpt.json" --out "$tmp/x.ckpt"
echo "{}" > "$tmp/x.ckpt.json"
# an output onto a file an input checkpoint comes with (its report, its .last)
expect_error "same file as --cnn" train dagger --model subpolicies --data "$tmp/none" --cnn "$tmp/x.ckpt" --init "$tmp/i.ckpt" --out "$tmp/x.ckpt.json"
echo "last" > "$tmp/x.ckpt.last"
expect_error "same file as --init" train dagger --model subpolicies --data "$tmp/none" --cnn "$tmp/c.ckpt" --init "$tmp/x.ckpt" --out "$tmp/x.ckpt.last"
rm -f "$tmp/x.ckpt.last"
expect_error "same file as --vqa" train rl --model pacman --data "$tmp/none" --vqa "$tmp/x.ckpt.json" --out "$tmp/x.ckpt"
expect_error "same file as --data" train cnn --data "$tmp/x.ckpt" --out "$tmp/x.ckpt"
# The same for the evaluators, the drawing commands and the report.
expect_error "same file as --subpolicies" eval subpolicies --data "$tmp/none" --subpolicies "$tmp/x.ckpt" --out "$tmp/x.ckpt"
expect_error "same file as --checkpoint" eval vqa --data "$tmp/none" --checkpoint "$tmp/x.ckpt" --json "$tmp/link.ckpt"
expect_error "same file as --checkpoint" eval cnn --data "$tmp/none" --checkpoint "$tmp/x.ckpt" --out "$tmp/x.ckpt"
expect_error "same file as --table" eval compare --table "$tmp/x.ckpt" --a A --b B --json "$tmp/x.ckpt"
expect_error "same file as --house" house map --house "$tmp/x.ckpt" --out "$tmp/x.ckpt"
expect_error "same file as --house" house render --house "$tmp/x.ckpt_rgb.png" --out "$tmp/x.ckpt"
expect_error "same as study" report "$tmp" --out "$tmp"
mkdir -p "$tmp/dset/houses" && echo "{}" > "$tmp/dset/dataset.json"
expect_error "same file as --data" eval vqa --data "$tmp/dset" --json "$tmp/dset/dataset.json"
expect_error "inside the houses of" eval vqa --data "$tmp/dset" --json "$tmp/dset/houses/house_1.json"
unchanged "$tmp/x.ckpt" "$sum"

# A second run on an output another run holds is refused; a lock file that
# no process holds (a killed run's) is taken over.
(exec 9>"$tmp/busy.ckpt.lock"; flock 9; echo 4242 >&9; sleep 30) &
for _ in $(seq 50); do [ -s "$tmp/busy.ckpt.lock" ] && break; sleep 0.1; done
expect_error "another run (pid 4242" train rl --model master --data "$tmp/none" --out "$tmp/busy.ckpt"
expect_error "another run" train bc --model master --data "$tmp/none" --out "$tmp/busy.ckpt"
kill %1 2>/dev/null; wait 2>/dev/null
echo 999999 > "$tmp/stale.ckpt.lock"
out=$("$nmc" train rl --model master --data "$tmp/none" --out "$tmp/stale.ckpt" 2>&1)
if grep -q "another run" <<<"$out" || ! grep -q "dataset.json" <<<"$out"; then
  echo "FAIL: a stale lock was not taken over: $(head -c 300 <<<"$out")"; fails=$((fails + 1))
fi
[ -e "$tmp/stale.ckpt.lock" ] && { echo "FAIL: the lock was left behind"; fails=$((fails + 1)); }

# models ship with one checkpoint missing: nothing of the old models changes.
mkdir -p "$tmp/study/data" "$tmp/study/rl" "$tmp/models"
python3 -c 'import json, sys; print(json.dumps({"config": json.load(open(sys.argv[1]))["dataset"]}))' \
  "$src/models/manifest.json" > "$tmp/study/data/dataset.json"
cp "$src/models/cnn.ckpt" "$tmp/study/cnn.ckpt"
cp "$src/models/vqa.ckpt" "$tmp/study/vqa.ckpt"
cp "$src/models/nmc_bc_master.ckpt" "$tmp/study/master.ckpt"
cp "$src/models/nmc_bc_subpolicies.ckpt" "$tmp/study/subpolicies.ckpt"
cp "$src/models/nmc_rl_master.ckpt" "$tmp/study/rl/master.ckpt"
cp "$src/models/nmc_rl_subpolicies.ckpt" "$tmp/study/rl/sub_find-object_bc_s1.ckpt"
cp "$src/models/pacman_bc.ckpt" "$tmp/study/pacman.ckpt"   # rl/pacman.ckpt missing
echo "old manifest" > "$tmp/models/manifest.json"
echo "old cnn" > "$tmp/models/cnn.ckpt"
msum=$(md5sum < "$tmp/models/manifest.json")
csum=$(md5sum < "$tmp/models/cnn.ckpt")
expect_error "rl/pacman.ckpt" models ship --study "$tmp/study" --out "$tmp/models"
unchanged "$tmp/models/manifest.json" "$msum"
unchanged "$tmp/models/cnn.ckpt" "$csum"
[ "$(ls "$tmp/models" | wc -l)" -eq 2 ] || { echo "FAIL: models ship added files"; fails=$((fails + 1)); }
cp "$src/models/pacman_rl.ckpt" "$tmp/study/rl/pacman.ckpt"
echo '{"rows": 5}' > "$tmp/study/eval_table1.json"
mkdir -p "$tmp/study/eval" && mv "$tmp/study/eval_table1.json" "$tmp/study/eval/table1.json"
expect_error "rows" models ship --study "$tmp/study" --out "$tmp/models"
unchanged "$tmp/models/manifest.json" "$msum"
expect_error "same as --study" models ship --study "$tmp/study" --out "$tmp/study/"
# A directory holding what models ship does not write is not replaced.
mkdir -p "$tmp/home" && echo "mine" > "$tmp/home/notes.txt"
expect_error "notes.txt" models ship --study "$tmp/study" --out "$tmp/home"
[ -f "$tmp/home/notes.txt" ] || { echo "FAIL: models ship removed a user's file"; fails=$((fails + 1)); }
# A complete study ships (swapped in whole); its manifest's settings are
# then sealed: an edit is refused before any model runs.
rm -f "$tmp/study/eval/table1.json"
if ! "$nmc" models ship --study "$tmp/study" --out "$tmp/models" --questions 1 > "$tmp/ship.log" 2>&1; then
  echo "FAIL: models ship of a complete study: $(tail -c 300 "$tmp/ship.log")"; fails=$((fails + 1))
fi
[ -f "$tmp/models/pacman_rl.ckpt" ] && [ ! -e "$tmp/models.lock" ] ||
  { echo "FAIL: the shipped directory is not whole, or its lock was left"; fails=$((fails + 1)); }
# No input may lie inside --out, which the ship replaces.
msum=$(md5sum < "$tmp/models/manifest.json")
expect_error "holds --best-file" models ship --study "$tmp/study" --out "$tmp/models" --best "PACMAN (BC)" \
  --best-agent pacman --best-file pacman="$tmp/models/pacman_rl.ckpt"
expect_error "holds --best-selection" models ship --study "$tmp/study" --out "$tmp/models/" --best "PACMAN (BC)" \
  --best-agent pacman --best-file pacman=pacman.ckpt --best-selection "$tmp/models/manifest.json"
unchanged "$tmp/models/manifest.json" "$msum"
# The best row on validation ships beside the paper rows, and the demo runs
# it first under its name; its flags are checked against each other first.
expect_error "need --best" models ship --study "$tmp/study" --out "$tmp/models_best" --best-agent pacman
expect_error "--best-agent" models ship --study "$tmp/study" --out "$tmp/models_best" --best "PACMAN (BC)" --best-agent forward --best-file pacman=pacman.ckpt
expect_error "'master' is not a model of a pacman row" models ship --study "$tmp/study" --out "$tmp/models_best" --best "PACMAN (BC)" --best-agent pacman --best-file master=master.ckpt
expect_error "subpolicies is missing" models ship --study "$tmp/study" --out "$tmp/models_best" --best "NMC (BC)" --best-agent nmc --best-file master=master.ckpt
expect_error "missing.ckpt" models ship --study "$tmp/study" --out "$tmp/models_best" --best "PACMAN (BC)" --best-agent pacman --best-file pacman=missing.ckpt
echo '{"rows": {"PACMAN (BC)": {"agent": "pacman"}}}' > "$tmp/pacman_table.json"
expect_error "was run by agent" models ship --study "$tmp/study" --out "$tmp/models_best" --table "$tmp/pacman_table.json" --best "PACMAN (BC)" --best-agent nmc --best-file master=master.ckpt subpolicies=subpolicies.ckpt
[ ! -e "$tmp/models_best" ] || { echo "FAIL: a refused models ship left its output"; fails=$((fails + 1)); }
cat > "$tmp/selection.json" <<'JSON'
{"chosen_by": "T-30 + T-50 accuracy on val",
 "validation": {"PACMAN (BC)": {"T-30": 41.25, "T-50": 33.75, "questions": 80}, "NMC (BC)": {"T-30": 1, "T-50": 2}}}
JSON
if ! "$nmc" models ship --study "$tmp/study" --out "$tmp/models_best" --questions 1 --best "PACMAN (BC)" \
     --best-agent pacman --best-file pacman=pacman.ckpt vqa=vqa.ckpt --best-selection "$tmp/selection.json" \
     > "$tmp/ship_best.log" 2>&1; then
  echo "FAIL: models ship --best: $(tail -c 300 "$tmp/ship_best.log")"; fails=$((fails + 1))
fi
python3 - "$tmp/models_best/manifest.json" <<'PY' || fails=$((fails + 1))
import json, sys
m = json.load(open(sys.argv[1]))
agents = list(m["regression"]["agents"])
ok = (m["best"]["label"] == "PACMAN (BC)" and m["best"]["agent"] == "pacman" and
      {"best_pacman", "best_vqa"} <= set(m["models"]) and "PACMAN (BC) (best on validation)" in agents)
if not ok:
    print(f"FAIL: the best row's manifest: {m.get('best')}, agents {agents}")
sys.exit(0 if ok else 1)
PY
if "$nmc" demo --models "$tmp/models_best" --questions 1 --out "$tmp/demo_best" > /dev/null 2>&1; then
  python3 - "$tmp/demo_best/index.html" <<'PY' || { echo "FAIL: the demo page does not name the best row first, with its validation scores"; fails=$((fails + 1)); }
import sys
page = open(sys.argv[1]).read()
best, paper = page.find("PACMAN (BC) (best on validation)"), page.find("NMC (BC+A3C)")
scores = "among 2 rows: T-30 41.2%, T-50 33.8% on 80 validation questions" in page  # its selection
sys.exit(0 if 0 <= best < paper and scores else 1)
PY
else
  echo "FAIL: demo on models with a best row"; fails=$((fails + 1))
fi
# Shipping again without --best into that folder drops the old best row's
# files (they are the command's own, not a user's) rather than refusing it.
if "$nmc" models ship --study "$tmp/study" --out "$tmp/models_best" --questions 1 > "$tmp/ship_again.log" 2>&1; then
  ls "$tmp/models_best" | grep -q '^best_' &&
    { echo "FAIL: a ship without --best kept an earlier best row's files"; fails=$((fails + 1)); }
else
  echo "FAIL: models ship over an earlier ship with a best row: $(tail -c 300 "$tmp/ship_again.log")"
  fails=$((fails + 1))
fi
python3 - "$tmp/models/manifest.json" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
m["dataset"]["agent"]["num_headings"] = 8
json.dump(m, open(sys.argv[1], "w"))
PY
expect_error "dataset" ask "what color is the sofa?" --models "$tmp/models"
# A manifest naming a file outside its directory, or swapping two roles'
# files, is refused before any model loads (task/manifest.h).
cp "$tmp/models/manifest.json" "$tmp/manifest.edited"
python3 - "$tmp/models/manifest.json" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
m["dataset"]["agent"]["num_headings"] = 40
m["models"]["cnn"]["file"] = "../study/cnn.ckpt"
json.dump(m, open(sys.argv[1], "w"))
PY
expect_error "models.cnn.file" demo --models "$tmp/models" --out "$tmp/demo_bad"
python3 - "$tmp/models/manifest.json" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
m["models"]["cnn"]["file"] = "cnn.ckpt"
m["models"]["pacman_rl"]["kind"] = "master"
json.dump(m, open(sys.argv[1], "w"))
PY
expect_error "models.pacman_rl.kind" demo --models "$tmp/models" --out "$tmp/demo_bad"
[ ! -e "$tmp/demo_bad" ] || { echo "FAIL: a refused demo left its output"; fails=$((fails + 1)); }

# Typed questions outside the templates, or without one answer in the
# house, are refused before any model loads, with the reason.
expect_error "matches none of the question templates" ask "is there a bed in the bedroom?" --models "$src/models"
expect_error "nearest supported phrasings" ask "how big is the sofa?" --models "$src/models"
expect_error "no single answer" ask "what colour is the couch in the bathroom?" --models "$src/models"

# A training run records its settings and dataset: a re-run of a finished
# run under other settings, or a resume on another dataset, is refused; a
# plain re-run writes nothing.
"$nmc" data build --preset tiny --out "$tmp/data" > /dev/null 2>&1 || { echo "FAIL: data build"; fails=$((fails + 1)); }
cp -r "$tmp/data" "$tmp/data2"
python3 - "$tmp/data2/dataset.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
d["config"]["target"]["near_m"] = d["config"]["target"]["near_m"] * 0.99  # another dataset
json.dump(d, open(sys.argv[1], "w"))
PY
"$nmc" train cnn --data "$tmp/data" --out "$tmp/cnn.ckpt" --set steps=2 batch=4 > /dev/null 2>&1 ||
  { echo "FAIL: train cnn"; fails=$((fails + 1)); }
csum=$(md5sum < "$tmp/cnn.ckpt")
"$nmc" train cnn --data "$tmp/data" --out "$tmp/cnn.ckpt" --set steps=2 batch=4 > /dev/null 2>&1 ||
  { echo "FAIL: a plain re-run of train cnn"; fails=$((fails + 1)); }
unchanged "$tmp/cnn.ckpt" "$csum"
expect_error "train_config.lr" train cnn --data "$tmp/data" --out "$tmp/cnn.ckpt" --set steps=2 batch=4 lr=0.5
expect_error "inputs.dataset" train cnn --data "$tmp/data2" --out "$tmp/cnn.ckpt" --set steps=3 batch=4
unchanged "$tmp/cnn.ckpt" "$csum"
# bench features prints what the targets compare, in one run: each batch's
# share of the renderer's own rate, and the encoder against sgemm.
"$nmc" bench features --data "$tmp/data" --cnn "$tmp/cnn.ckpt" --seconds 0.05 > "$tmp/bench.json" 2> /dev/null &&
python3 - "$tmp/bench.json" <<'PY' || { echo "FAIL: bench features' JSON"; fails=$((fails + 1)); }
import json, sys
d = json.load(open(sys.argv[1]))
assert d["renderer_two_threads_frames_per_s"] > 0
assert [r["batch"] for r in d["uncached"]] == [1, 16, 64, 256] and all(r["over_renderer"] > 0 for r in d["uncached"])
e = d["encoder"]
assert e["flop_per_frame"] == 2 * 25 * (3 * 8 * 64 * 64 + 8 * 16 * 32 * 32 + 16 * 32 * 16 * 16 + 32 * 32 * 8 * 8)
assert e["frames_per_s"] > 0 and e["sgemm_1024_gflop_per_s"] > 0 and 0 < e["pipeline_bound_over_renderer"] < 1
PY
# A finished run whose resume state was deleted is not trained again
# silently: whether it finished can no longer be told.
"$nmc" train bc --data "$tmp/data" --cnn "$tmp/cnn.ckpt" --model pacman --out "$tmp/pac.ckpt" --set epochs=1 > /dev/null 2>&1 ||
  { echo "FAIL: train bc"; fails=$((fails + 1)); }
psum=$(md5sum < "$tmp/pac.ckpt")
# A re-run of the finished run on another CNN is refused, not "kept".
"$nmc" train cnn --data "$tmp/data" --out "$tmp/cnn2.ckpt" --set steps=1 batch=4 > /dev/null 2>&1 ||
  { echo "FAIL: train cnn (a second one)"; fails=$((fails + 1)); }
expect_error "inputs.files.cnn" train bc --data "$tmp/data" --cnn "$tmp/cnn2.ckpt" --model pacman --out "$tmp/pac.ckpt" --set epochs=1
unchanged "$tmp/pac.ckpt" "$psum"
# A resume under other settings is refused before any data is read: this
# copy of the dataset lacks paths.bin, which the feature work needs first.
cp -r "$tmp/data" "$tmp/data_nopaths" && rm -f "$tmp/data_nopaths/paths.bin"
expect_error "train_config.lr" train bc --data "$tmp/data_nopaths" --cnn "$tmp/cnn.ckpt" --model pacman --out "$tmp/pac.ckpt" --set epochs=2 lr=0.5
unchanged "$tmp/pac.ckpt" "$psum"
# The same rule as BC's below for RL: a finished run whose .last was
# deleted is not trained again silently.
"$nmc" train rl --data "$tmp/data" --cnn "$tmp/cnn.ckpt" --model subpolicies --task exit-room --out "$tmp/rl.ckpt" \
  --set env_steps=40 episodes_per_update=2 eval_every=0 > /dev/null 2>&1 || { echo "FAIL: train rl"; fails=$((fails + 1)); }
rsum=$(md5sum < "$tmp/rl.ckpt")
rm -f "$tmp/rl.ckpt.last"
expect_error "rl.ckpt.last" train rl --data "$tmp/data" --cnn "$tmp/cnn.ckpt" --model subpolicies --task exit-room --out "$tmp/rl.ckpt" \
  --set env_steps=40 episodes_per_update=2 eval_every=0
unchanged "$tmp/rl.ckpt" "$rsum"
# DAgger on a dataset whose question vocabulary is not its init's is
# refused (tiny houses from other seeds give other words).
"$nmc" data build --preset tiny --set first_seed=500 --out "$tmp/data_other" > /dev/null 2>&1 ||
  { echo "FAIL: data build (other seeds)"; fails=$((fails + 1)); }
expect_error "vocabulary" train dagger --data "$tmp/data_other" --cnn "$tmp/cnn.ckpt" --model pacman --init "$tmp/pac.ckpt" --out "$tmp/dag_other.ckpt" --set iterations=1
[ ! -e "$tmp/dag_other.ckpt" ] || { echo "FAIL: a refused DAgger run wrote its checkpoint"; fails=$((fails + 1)); }
# A .last of another kind of run (here BC's, under a DAgger --out) is not
# resumed.
cp "$tmp/pac.ckpt.last" "$tmp/dag.ckpt.last"
expect_error "resume state of a bc run" train dagger --data "$tmp/data" --cnn "$tmp/cnn.ckpt" --model pacman --init "$tmp/pac.ckpt" --out "$tmp/dag.ckpt" --set iterations=1
rm -f "$tmp/pac.ckpt.last"
expect_error "pac.ckpt.last" train bc --data "$tmp/data" --cnn "$tmp/cnn.ckpt" --model pacman --out "$tmp/pac.ckpt" --set epochs=1
unchanged "$tmp/pac.ckpt" "$psum"
# VQA and DAgger keep the same two rules: a re-run of a finished run on
# another input is refused, and so is one whose .last was deleted.
"$nmc" train vqa --data "$tmp/data" --cnn "$tmp/cnn.ckpt" --out "$tmp/vqa.ckpt" --set epochs=1 > /dev/null 2>&1 ||
  { echo "FAIL: train vqa"; fails=$((fails + 1)); }
vsum=$(md5sum < "$tmp/vqa.ckpt")
expect_error "inputs.files.cnn" train vqa --data "$tmp/data" --cnn "$tmp/cnn2.ckpt" --out "$tmp/vqa.ckpt" --set epochs=1
rm -f "$tmp/vqa.ckpt.last"
expect_error "vqa.ckpt.last" train vqa --data "$tmp/data" --cnn "$tmp/cnn.ckpt" --out "$tmp/vqa.ckpt" --set epochs=1
unchanged "$tmp/vqa.ckpt" "$vsum"
dagger=(train dagger --data "$tmp/data" --model pacman --init "$tmp/pac.ckpt" --out "$tmp/dag_ok.ckpt"
        --set iterations=1 episodes_per_round=4 epochs_per_iteration=1)
"$nmc" "${dagger[@]}" --cnn "$tmp/cnn.ckpt" > "$tmp/dag_ok.log" 2>&1 ||
  { echo "FAIL: train dagger: $(tail -c 300 "$tmp/dag_ok.log")"; fails=$((fails + 1)); }
dsum=$(md5sum < "$tmp/dag_ok.ckpt")
expect_error "inputs.files.cnn" "${dagger[@]}" --cnn "$tmp/cnn2.ckpt"
rm -f "$tmp/dag_ok.ckpt.last"
expect_error "dag_ok.ckpt.last" "${dagger[@]}" --cnn "$tmp/cnn.ckpt"
unchanged "$tmp/dag_ok.ckpt" "$dsum"

# A FIFO (or any file that is not a regular file) given as an input is
# refused at once by the shared reader, not read for ever.
mkfifo "$tmp/fifo"
mkdir -p "$tmp/fifo_data" && ln -s ../fifo "$tmp/fifo_data/dataset.json"
for args in "house map --house $tmp/fifo --out $tmp/fifo_map.png" \
            "data build --config $tmp/fifo --out $tmp/fifo_built" \
            "eval eqa --data $tmp/fifo_data --model random --out $tmp/fifo_eval" \
            "ask what_color --data $tmp/data --cnn $tmp/fifo --question-id 0" \
            "train dagger --data $tmp/data --cnn $tmp/cnn.ckpt --model pacman --init $tmp/fifo --out $tmp/fifo_dag.ckpt" \
            "episode render --traces $tmp/fifo --data $tmp/data --out $tmp/fifo_render" \
            "models ship --study $tmp/study --out $tmp/fifo_models --best best --best-agent pacman --best-file pacman=pacman.ckpt --best-selection $tmp/fifo"; do
  # shellcheck disable=SC2086
  out=$(OMP_WAIT_POLICY=PASSIVE timeout 60 "$nmc" $args 2>&1); rc=$?
  if [ $rc -ne 2 ] || ! grep -q "not a regular file" <<<"$out"; then
    echo "FAIL: nmc $args with a FIFO (exit $rc): $(head -c 300 <<<"$out")"; fails=$((fails + 1))
  fi
done
[ ! -e "$tmp/fifo_eval" ] && [ ! -e "$tmp/fifo_built" ] && [ ! -e "$tmp/fifo_dag.ckpt" ] && [ ! -e "$tmp/fifo_models" ] &&
  [ ! -e "$tmp/fifo_render" ] && [ ! -e "$tmp/fifo_render.lock" ] && ! ls -d "$tmp"/fifo_render.tmp.* > /dev/null 2>&1 ||
  { echo "FAIL: a refused FIFO input left an output"; fails=$((fails + 1)); }

# eval master never writes into a shipped models directory.
mkdir -p "$tmp/models_copy" && cp "$src/models/"* "$tmp/models_copy/"
expect_error "inside the models directory" eval master --data "$tmp/data" --models "$tmp/models_copy" --json "$tmp/models_copy/m.json"
[ ! -e "$tmp/models_copy/m.json" ] && [ ! -e "$tmp/models_copy/m.json.lock" ] ||
  { echo "FAIL: eval master wrote into the models directory"; fails=$((fails + 1)); }
rm -rf "$tmp/models_copy"

# Seeds: refused, not wrapped, by every command that takes one.
for seed in -1 18446744073709551616 99999999999999999999999 1e3 " 7"; do
  expect_error "--house-seed" demo --house-seed "$seed" --out "$tmp/demo"
  expect_error "--house-seed" ask "what color is the sofa?" --house-seed "$seed"
  expect_error "--seed" house generate --seed "$seed" --out "$tmp/h.json"
done
expect_error "--seed" house generate --seed 18446744073709551615 --count 2 --out "$tmp/hs"

left=$(find "$tmp" -name '*.tmp.*' -o -name '*.old.*' | wc -l)
[ "$left" -eq 0 ] || { echo "FAIL: $left temporary file(s) left behind"; fails=$((fails + 1)); }
if [ "$fails" -gt 0 ]; then
  echo "$fails file check(s) failed"
  exit 1
fi
echo "all file checks passed"
