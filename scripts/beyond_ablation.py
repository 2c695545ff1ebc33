#!/usr/bin/env python3
"""The ablation of scripts/beyond.sh's additions: each addition
alone and together against the row it extends, with the paired answer
accuracy difference and its 95% interval at T-10 / T-30 / T-50 (`nmc eval
compare`, OUT/eval/compare_*.json), the distance difference at T-50, and
what the addition cost in minutes of this machine (the runs' own reports),
as Markdown:

    scripts/beyond_ablation.py OUT [STUDY]

A comparison that was not run is left out; a cost whose report is missing
is shown as "-". Costs are wall-clock minutes of the runs as they ran
(other runs may have shared the cores; the README says which did)."""
import json
import os
import sys

# (addition, comparison file, the runs it took: reports relative to OUT)
ADDITIONS = [
    ("DAgger, sub-policies only", "compare_dagger_sub", ["dagger_subpolicies.ckpt.json"]),
    ("DAgger, sub-policies and master", "compare_dagger",
     ["dagger_subpolicies.ckpt.json", "dagger_master.ckpt.json"]),
    ("DAgger (PACMAN)", "compare_dagger_pacman", ["dagger_pacman.ckpt.json"]),
    ("DAgger, then RL (NMC, equal budget)", "compare_dagger_rl",
     ["dagger1_subpolicies.ckpt.json", "dagger1_master.ckpt.json", "rl/sub_exit-room_dagger.ckpt.json",
      "rl/sub_find-room_dagger.ckpt.json", "rl/sub_find-object_dagger.ckpt.json", "rl/master_dagger.ckpt.json"]),
    ("DAgger, then REINFORCE (PACMAN, equal budget)", "compare_dagger_rl_pacman",
     ["dagger1_pacman.ckpt.json", "rl/pacman_dagger.ckpt.json"]),
    ("agent-view VQA (NMC (BC))", "compare_av_nmc_bc", ["vqa_agent_view.ckpt.json"]),
    ("agent-view VQA (NMC (BC+A3C))", "compare_av_nmc_bc_a3c", ["vqa_agent_view.ckpt.json"]),
    ("agent-view VQA (PACMAN (BC))", "compare_av_pacman_bc", ["vqa_agent_view.ckpt.json"]),
    ("agent-view VQA (PACMAN (BC+REINFORCE))", "compare_av_pacman_bc_reinforce", ["vqa_agent_view.ckpt.json"]),
    ("agent-view VQA (random)", "compare_av_random", ["vqa_agent_view.ckpt.json"]),
    ("agent-view VQA (oracle: the expert's frames)", "compare_av_oracle", ["vqa_agent_view.ckpt.json"]),
    ("random agent's views in the agent-view VQA (NMC (BC+A3C))", "compare_av_random_views_nmc_bc_a3c", []),
    ("random agent's views in the agent-view VQA (random)", "compare_av_random_views_random", []),
    ("DAgger and agent-view VQA together (NMC)", "compare_dagger_av",
     ["dagger_subpolicies.ckpt.json", "dagger_master.ckpt.json", "vqa_agent_view.ckpt.json"]),
    ("DAgger and agent-view VQA together (PACMAN)", "compare_dagger_pacman_av",
     ["dagger_pacman.ckpt.json", "vqa_agent_view.ckpt.json"]),
    ("the master's answer label after find-object (NMC (BC+DAgger))", "compare_dagger_answer_label",
     ["dagger_master_answer.ckpt.json"]),
    ("DAgger, then RL, and agent-view VQA (NMC)", "compare_dagger_rl_av",
     ["dagger1_subpolicies.ckpt.json", "dagger1_master.ckpt.json", "rl/sub_exit-room_dagger.ckpt.json",
      "rl/sub_find-room_dagger.ckpt.json", "rl/sub_find-object_dagger.ckpt.json", "rl/master_dagger.ckpt.json",
      "vqa_agent_view.ckpt.json"]),
    ("DAgger, then REINFORCE, and agent-view VQA (PACMAN)", "compare_dagger_rl_pacman_av",
     ["dagger1_pacman.ckpt.json", "rl/pacman_dagger.ckpt.json", "vqa_agent_view.ckpt.json"]),
]
# The RL rows over their RL seeds: (addition, comparison file of seed 1; seed
# k's is <file>_s<k>, the same RL seed on both sides).
SEEDED = [
    ("DAgger, then RL (NMC, equal budget)", "compare_dagger_rl"),
    ("DAgger, then REINFORCE (PACMAN, equal budget)", "compare_dagger_rl_pacman"),
]


def cell(c, digits=1):
    return f"{c['mean']:+.{digits}f} [{c['lo']:+.{digits}f}, {c['hi']:+.{digits}f}]"


def minutes(out, reports):
    total = 0.0
    for r in reports:
        p = os.path.join(out, r)
        if not os.path.exists(p):
            return "-"
        total += json.load(open(p)).get("seconds", 0.0)
    return f"{total / 60:.0f}" if reports else "0"


def main(argv):
    if len(argv) < 2:
        sys.exit("usage: scripts/beyond_ablation.py OUT")
    out = argv[1]
    print("| addition | row | against | accuracy T-10 | T-30 | T-50 | dT T-50 (m, lower: closer) | pairs | cost (min) |")
    print("|---|---|---|---|---|---|---|---|---|")
    for name, comp, reports in ADDITIONS:
        p = os.path.join(out, "eval", comp + ".json")
        if not os.path.exists(p):
            continue
        c = json.load(open(p))
        col = c["columns"]
        print(f"| {name} | {c['a']} | {c['b']} | {cell(col['T-10']['accuracy'])} | "
              f"{cell(col['T-30']['accuracy'])} | {cell(col['T-50']['accuracy'])} | "
              f"{cell(col['T-50']['dT'], 2)} | {col['T-50']['pairs']} | {minutes(out, reports)} |")
    seeded(out)


def seeded(out):
    """Each RL seed's paired difference, and their mean: the spread across
    seeds is the RL run's own noise, which one seed's interval leaves out."""
    rows = []
    for name, comp in SEEDED:
        per_seed = []
        for seed in range(1, 10):
            p = os.path.join(out, "eval", comp + ("" if seed == 1 else f"_s{seed}") + ".json")
            if os.path.exists(p):
                per_seed.append((seed, json.load(open(p))))
        if len(per_seed) > 1:
            rows.append((name, per_seed))
    if not rows:
        return
    print()
    print("Over RL seeds (each seed's paired accuracy difference against the paper row's run of that seed; "
          "the master's seeds share seed 1's sub-policies on both sides, as the paper rows do):")
    print()
    print("| addition | seed | row | against | accuracy T-10 | T-30 | T-50 |")
    print("|---|---|---|---|---|---|---|")
    for name, per_seed in rows:
        for seed, c in per_seed:
            col = c["columns"]
            print(f"| {name} | {seed} | {c['a']} | {c['b']} | {cell(col['T-10']['accuracy'])} | "
                  f"{cell(col['T-30']['accuracy'])} | {cell(col['T-50']['accuracy'])} |")
        means = [sum(c["columns"][t]["accuracy"]["mean"] for _, c in per_seed) / len(per_seed)
                 for t in ("T-10", "T-30", "T-50")]
        print(f"| {name} | mean of {len(per_seed)} | | | {means[0]:+.1f} | {means[1]:+.1f} | {means[2]:+.1f} |")


if __name__ == "__main__":
    main(sys.argv)
