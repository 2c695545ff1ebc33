#!/usr/bin/env python3
"""Markdown summary of scripts/ablation.sh's outputs:
    scripts/ablation_summary.py OUT [SMALL] > OUT/summary.md
Every rate comes with its count and a 95% Wilson interval (success rates,
VQA accuracy); PACMAN's Table 1 rows with their bootstrap intervals and the
paired differences that `nmc eval compare` wrote (OUT/compare_*.json)."""
import json
import os
import sys

from wilson import wilson_cell

out = sys.argv[1]
small = sys.argv[2] if len(sys.argv) > 2 else "out/small"


def load(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def wilson(p, n):
    """95% Wilson interval of a rate p (0..1) over n trials, in percent."""
    return wilson_cell(p, n) if n else "-"


times = {}
if os.path.exists(os.path.join(out, "times.jsonl")):
    for line in open(os.path.join(out, "times.jsonl")):
        try:
            r = json.loads(line)
        except ValueError:
            continue
        times[r["step"]] = r


def secs(step):
    r = times.get(step)
    return f"{r['seconds']:.0f}" if r else "-"


def per_100_steps(step):
    r = times.get(step)
    return f"{100 * r['seconds'] / r['cnn_steps']:.0f}" if r and r.get("cnn_steps") else "-"


print("# Model ablations on the small preset\n")
print(f"Made by `scripts/ablation.sh {small} {out}`; every variant against a baseline trained by")
print("the same binary with the same seed, data and lengths (CNN 3,000 steps, VQA 200 epochs,")
print("BC 15 epochs). Small splits: rates carry their counts and 95% Wilson intervals.\n")

print("## CNN (validation frames)\n")
print("| CNN | steps | pixel acc | mIoU | depth err (m) | rgb err | loss | s / 100 steps (idle) |")
print("|---|---|---|---|---|---|---|---|")
base_cnn = f"{out}/cnn_base.ckpt.json"  # scripts/ablation.sh copies SMALL's report here
if not os.path.exists(base_cnn):
    base_cnn = f"{small}/cnn.ckpt.json"
for name, path, cost in (("64, small decoder (baseline)", base_cnn, "base"),
                         ("64, EQA decoder", f"{out}/cnn_eqa.ckpt.json", "eqa"),
                         ("64, small decoder", f"{out}/cnn_64s1600.ckpt.json", "base"),
                         ("128, small decoder", f"{out}/cnn_128.ckpt.json", "128")):
    j = load(path)
    if not j:
        print(f"| {name} | missing |||||")
        continue
    v = j["validation"]
    steps = j.get("config", {}).get("steps", "-")
    print(f"| {name} | {steps} | {100 * v['pixel_accuracy']:.1f}% | {100 * v['mean_iou']:.1f}% | "
          f"{v['depth_error_m']:.3f} | {v['rgb_error']:.3f} | {v['loss']:.3f} | {per_100_steps('cnn_cost_' + cost)} |")
print("\nThe 64 / 128 metrics are each on frames of their own size (same poses). The 128 CNN")
print("was stopped at 1,600 steps (its 3,000 took too long for the session), so it is compared")
print("with a 64 CNN of the same 1,600 steps; the downstream rows below use each CNN.\n")

print("## VQA (ground-truth navigation: last 5 frames of the expert path)\n")
print("| VQA | val accuracy | test accuracy | train s |")
print("|---|---|---|---|")
for name, key in (("baseline (64, small-decoder CNN)", "base"), ("EQA's question transforms", "qtr"),
                  ("on the EQA-decoder CNN", "cnn_eqa"), ("64, CNN of 1,600 steps", "64s1600"),
                  ("128x128 frames, CNN of 1,600 steps", "128")):
    j = load(f"{out}/vqa_{key}_eval.json")
    if not j:
        print(f"| {name} | missing | | |")
        continue
    print(f"| {name} | {wilson(j['val']['accuracy'], j['val']['count'])} (n={j['val']['count']}) | "
          f"{wilson(j['test']['accuracy'], j['test']['count'])} (n={j['test']['count']}) | {secs('vqa_' + key)} |")

print("\n## Sub-policies after BC (val; success %, 95% Wilson)\n")
print("| sub-policies | spawns | exit-room | find-room | find-object | BC val acc (exit / room / object) | BC s |")
print("|---|---|---|---|---|---|---|")
for name, key in (("baseline (64)", "base"), ("image dropout 0.5", "drop"),
                  ("EQA-decoder CNN", "cnn_eqa"), ("64, CNN of 1,600 steps", "64s1600"),
                  ("128x128, CNN of 1,600 steps", "128")):
    e = load(f"{out}/eval_sub_{key}.json")
    b = load(f"{out}/sub_{key}.ckpt.json")
    if not e:
        print(f"| {name} | missing ||||||")
        continue
    acc = "-"
    if b:
        t = b["val_per_task"]
        acc = " / ".join(f"{100 * t[k]['accuracy']:.1f}" for k in ("exit-room", "find-room", "find-object"))
    for spawns, rows in (("expert-step", e["bc"]), ("suitable-room", e["suitable-room"]["bc"])):
        cells = " | ".join(wilson(rows[k]["success_pct"] / 100, rows[k]["episodes"]) +
                           f" (n={rows[k]['episodes']})" for k in ("exit-room", "find-room", "find-object"))
        print(f"| {name} | {spawns} | {cells} | {acc} | {secs('bc_sub_' + key)} |")

print("\n## The master after BC (val)\n")
print("| master | BC val loss | BC val acc | teacher-forced IoU (multiset) | free-running IoU (ordered / multiset) | BC s |")
print("|---|---|---|---|---|---|")
for name, key in (("baseline", "base"), ("image dropout 0.5", "drop")):
    b = load(f"{out}/master_{key}.ckpt.json")
    e = load(f"{out}/master_{key}.ckpt.eval.json")
    if not b or not e:
        print(f"| {name} | missing |||||")
        continue
    fr = e["free_running"]
    print(f"| {name} | {b['val']['loss']:.4f} | {100 * b['val']['accuracy']:.2f}% | {100 * e['iou']:.1f}% | "
          f"{100 * fr['ordered_iou']:.1f}% / {100 * fr['multiset_iou']:.1f}% (n={fr['questions']}) | "
          f"{secs('bc_master_' + key)} |")

print("\n## PACMAN after BC\n")
print("| PACMAN | BC val loss | BC val acc | T-10 dT / acc | T-30 dT / acc | T-50 dT / acc |")
print("|---|---|---|---|---|---|")
for name, key in (("baseline", "base"), ("image dropout 0.5", "drop"), ("EQA's question transform", "qtr")):
    b = load(f"{out}/pac_{key}.ckpt.json")
    t = load(f"{out}/eqa_{key}/table1.json")
    if not b or not t:
        print(f"| {name} | missing |||||")
        continue
    row = next(iter(t["rows"].values()))
    cols = []
    for k in ("T-10", "T-30", "T-50"):
        c = row[k]
        ci = c.get("ci95", {})
        cols.append(f"{c['dT']:.2f} [{ci['dT']['lo']:.2f}, {ci['dT']['hi']:.2f}] / "
                    f"{c['accuracy']:.1f} [{ci['accuracy']['lo']:.1f}, {ci['accuracy']['hi']:.1f}]"
                    if ci else f"{c['dT']:.2f} / {c['accuracy']:.1f}")
    print(f"| {name} | {b['val']['loss']:.4f} | {100 * b['val']['accuracy']:.2f}% | " + " | ".join(cols) + " |")
print("\nTable 1 protocol: test split, 78 questions x T-10/30/50, the baseline VQA, symmetric warm start.")
for key in ("drop", "qtr"):
    c = load(f"{out}/compare_{key}.json")
    if not c:
        continue
    print(f"\nPaired {key} - baseline (same questions and spawns, 10,000 bootstrap resamples):\n")
    print("| T-k | dT diff [95%] | accuracy diff [95%] |")
    print("|---|---|---|")
    for k in ("T-10", "T-30", "T-50"):
        d = c.get("columns", {}).get(k)
        if not d:
            continue
        def f(m, digits):
            x = d[m]
            return f"{x['mean']:+.{digits}f} [{x['lo']:+.{digits}f}, {x['hi']:+.{digits}f}]"
        print(f"| {k} | {f('dT', 2)} | {f('accuracy', 1)} |")

print("\n## Cost of 128x128 frames (idle machine)\n")
print("| frames | CNN training, s / 100 steps | features, frames/s at batch 1 / 16 / 64 (CNN share at 64) "
      "| expert-path frames/s | sub-policy A2C env steps/s (find-object, from BC) |")
print("|---|---|---|---|---|")
for size, cost in (("64", "base"), ("128", "128")):
    f = load(f"{out}/bench_features_{size}.json")
    r = load(f"{out}/bench_rl_{size}.json")
    if f:
        u = {x["batch"]: x for x in f["uncached"]}
        feats = " / ".join(f"{u[b]['frames_per_s']:,.0f}" for b in (1, 16, 64) if b in u)
        feats += f" ({100 * u[64]['cnn_share']:.0f}%)" if 64 in u else ""
        paths = f"{f['expert_paths']['queries_per_s']:,.0f}"
    else:
        feats = paths = "missing"
    rl = f"{r['rl']['env_steps_per_s']:,.0f}" if r else "missing"
    print(f"| {size}x{size} | {per_100_steps('cnn_cost_' + cost)} | {feats} | {paths} | {rl} |")
print("\n`nmc bench features` and `nmc bench rl` (8 timed updates of 64 episodes); CNN steps timed by")
print("fresh `nmc train cnn` runs without evaluation (150 steps at 64, 60 at 128).")
