#!/usr/bin/env bash
# The study report in a real browser (ctest report.chromium, integration):
# a small study on the tiny preset with quickly trained models of its own
# (the shipped ones read another dataset's words and are refused), nmc
# report, then headless Chromium takes a screenshot and dumps the DOM after
# the page's own check ran; the page must show its tables and every image.
#   scripts/report_check.sh NMC WORK
set -euo pipefail
cd "$(dirname "$0")/.."
nmc="${1:?usage: report_check.sh NMC WORK}"
work="${2:?usage: report_check.sh NMC WORK}"
browser="$(command -v chromium || command -v chromium-browser || true)"
[ -n "$browser" ] || { echo "report_check: chromium is not installed (scripts/bootstrap.sh test installs it)" >&2; exit 1; }
rm -rf "$work"
study="$work/study"
mkdir -p "$study/eval"
$nmc data build --preset tiny --out "$study/data" > /dev/null
$nmc data stats "$study/data" > "$study/stats.txt"
d=(--data "$study/data")
$nmc train cnn "${d[@]}" --out "$study/cnn.ckpt" --set steps=20 > /dev/null
$nmc train vqa "${d[@]}" --cnn "$study/cnn.ckpt" --out "$study/vqa.ckpt" --set epochs=2 > /dev/null
for model in master subpolicies pacman; do
  $nmc train bc "${d[@]}" --cnn "$study/cnn.ckpt" --model $model --out "$study/$model.ckpt" \
    --set epochs=1 > /dev/null
done
ev=("${d[@]}" --cnn "$study/cnn.ckpt" --vqa "$study/vqa.ckpt" --out "$study/eval" --split val)
$nmc eval eqa "${ev[@]}" --model nmc --master "$study/master.ckpt" \
  --subpolicies "$study/subpolicies.ckpt" --label "NMC (BC)" > /dev/null
$nmc eval eqa "${ev[@]}" --model pacman --pacman "$study/pacman.ckpt" --label "PACMAN (BC)" > /dev/null
$nmc eval eqa "${ev[@]}" --model random oracle > /dev/null
$nmc eval subpolicies "${d[@]}" --cnn "$study/cnn.ckpt" \
  --subpolicies "$study/subpolicies.ckpt" --out "$study/eval_subpolicies.json" > /dev/null
$nmc report "$study" --out "$work/report" --title "report check"
page="file://$(realpath "$work/report/index.html")"
flags=(--headless --no-sandbox --disable-gpu --hide-scrollbars --virtual-time-budget=10000)
"$browser" "${flags[@]}" --window-size=1400,2400 --screenshot="$work/shot.png" "$page" 2> "$work/chromium.log"
"$browser" "${flags[@]}" --dump-dom "$page" > "$work/dom.html" 2>> "$work/chromium.log"
python3 - "$work" <<'PY'
import re, struct, sys, zlib
work = sys.argv[1]
dom = open(f"{work}/dom.html", encoding="utf-8").read()
m = re.search(r"rendered: images (\d+)/(\d+), tables (\d+), table rows (\d+)", dom)
if not m:
    sys.exit("report_check: the page's render check did not run in Chromium")
ok, total, tables, rows = map(int, m.groups())
print(f"report_check: images {ok}/{total}, tables {tables}, table rows {rows}")
if total < 5 or ok != total:
    sys.exit(f"report_check: {total - ok} of {total} images did not load")
# Table 1, RL seeds and sub-policy success (the paired NMC - PACMAN table
# needs the fine-tuned rows, which this quick study does not train).
if tables < 3 or rows < 20:
    sys.exit("report_check: the tables did not render")
for needle in ("NMC (BC)", "PACMAN (BC)", "paper: NMC (BC+A3C)"):
    if needle not in dom:
        sys.exit(f"report_check: '{needle}' is not on the page")
# The screenshot: a PNG of the requested size that is not one flat colour.
png = open(f"{work}/shot.png", "rb").read()
if png[:8] != b"\x89PNG\r\n\x1a\n":
    sys.exit("report_check: no screenshot")
w, h = struct.unpack(">II", png[16:24])
idat, pos = b"", 8
while pos < len(png):
    n, kind = struct.unpack(">I4s", png[pos:pos + 8])
    if kind == b"IDAT":
        idat += png[pos + 8:pos + 8 + n]
    pos += 12 + n
raw = zlib.decompress(idat)
distinct = len(set(raw[i:i + 3] for i in range(1, min(len(raw), 3_000_000), 97)))
print(f"report_check: screenshot {w}x{h}, {distinct} distinct sampled colours")
if (w, h) != (1400, 2400) or distinct < 20:
    sys.exit("report_check: the screenshot looks blank")
PY
echo "report_check: ok ($work/shot.png)"
