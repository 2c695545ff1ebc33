#!/usr/bin/env bash
# RL scaling over ranks (docs/distributed.md, "Scaling"): nmc bench rl in
# one process with 1 thread, then on 2 ranks x 1 thread (nmc launch), with
# learning included; the gradient all-reduce on loopback (nmc bench
# allreduce, both model presets); and a projection for 8 and 64 ranks from
# the measured compute per update and a ring all-reduce's cost over a
# stated network. Prints one JSON document.
#   scripts/dist_scaling.sh DATA CNN INIT [UPDATES]
#     DATA: a dataset (the small preset's), CNN its CNN checkpoint, INIT a
#     BC sub-policies checkpoint (the BC+A3C workload); UPDATES timed (24)
set -euo pipefail
cd "$(dirname "$0")/.."
[ $# -ge 3 ] || { sed -n 2,11p "$0" >&2; exit 2; }
data=$1 cnn=$2 init=$3 updates=${4:-24}
nmc="${NMC:-build/release/apps/nmc/nmc}"
tmp=$(mktemp -d /tmp/nmc-scaling.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
bench=(bench rl --data "$data" --cnn "$cnn" --init "$init" --updates "$updates" --set threads=1)
for rollout in episodes n-step; do
  "$nmc" "${bench[@]}" rollout=$rollout > "$tmp/one_$rollout.json" 2> "$tmp/one_$rollout.err"
  "$nmc" launch -n 2 -- "${bench[@]}" rollout=$rollout > "$tmp/two_$rollout.json" 2> "$tmp/two_$rollout.err"
done
for preset in cpu paper; do
  "$nmc" launch -n 2 -- bench allreduce --preset $preset > "$tmp/ar_$preset.json" 2> "$tmp/ar_$preset.err"
done
python3 - "$tmp" <<'EOF'
import json, os, sys
tmp = sys.argv[1]
load = lambda f: json.load(open(os.path.join(tmp, f)))
out = {"what": "sub-policy A2C env steps/s, learning included, 1 thread per rank (nmc bench rl)"}
one0 = load("one_episodes.json")
out["machine"] = one0["machine"]
for rollout in ("episodes", "n-step"):
    one, two = load(f"one_{rollout}.json")["rl"], load(f"two_{rollout}.json")["rl"]
    out[rollout] = {"one_process_steps_per_s": one["env_steps_per_s"],
                    "two_ranks_steps_per_s": two["env_steps_per_s"],
                    "speedup": two["env_steps_per_s"] / one["env_steps_per_s"],
                    "seconds_per_update_one": one["seconds_per_update"],
                    "seconds_per_update_two": two["seconds_per_update"],
                    "episodes_per_update_per_rank": one["episodes_per_update"]}
ar = {p: load(f"ar_{p}.json") for p in ("cpu", "paper")}
out["allreduce_loopback_2_ranks"] = {p: {m: ar[p][m] for m in ("subpolicies", "master", "pacman")}
                                     for p in ar}
# Projection: a rank's update is its compute (the one-process update:
# each rank steps its own environments) plus the all-reduce of the trained
# task policy's gradient (a third of the sub-policies) by a ring: 2 (N - 1) / N
# of its bytes over the link, plus 2 (N - 1) latencies for it and for the
# update's ~8 small reductions (counts, advantage moments, curriculum).
ep = out["episodes"]
compute = ep["seconds_per_update_one"]
rank_rate = ep["one_process_steps_per_s"]
proj = {}
for preset in ("cpu", "paper"):
    grad_bytes = ar[preset]["subpolicies"]["megabytes"] * 1e6 / 3
    for net, bw, lat in (("10 GbE", 1.25e9, 50e-6), ("1 GbE", 0.125e9, 100e-6)):
        rows = {}
        for n in (2, 8, 64):
            t_ar = 2 * (n - 1) / n * grad_bytes / bw + 2 * (n - 1) * lat * 9
            eff = compute / (compute + t_ar)
            rows[str(n)] = {"efficiency": eff, "steps_per_s": n * rank_rate * eff}
        proj[f"{preset} preset, {net}"] = rows
out["projection"] = {"assumes": "compute per update as measured for one rank (1 thread), each rank on its "
                                "own core; ring all-reduce of the trained task policy's gradient; "
                                "a straggler-free synchronous update (complete episodes wait for the "
                                "longest: not modelled)",
                     "compute_seconds_per_update": compute, "rows": proj}
print(json.dumps(out, indent=2))
EOF
