#!/usr/bin/env python3
"""Beyond the paper (docs/training.md, "Beyond the paper"), on top of a
finished study (scripts/pipeline.sh PRESET STUDY), as one declarative list
of jobs run by scripts/study_driver.py:

    scripts/beyond.sh STUDY [OUT]          (default OUT: STUDY/beyond)

Its parts (STEPS, in this order; default all), each adding its rows to
Table 1 on test (the study's rows copied first) as soon as it is trained:
  dagger_sub     DAgger (nmc train dagger) for the sub-policies from the
                 study's BC sub-policies; eval subpolicies on val; the row
                 NMC (BC+DAgger sub-policies) (the BC master on them);
  dagger_pacman  DAgger for PACMAN from its BC checkpoint: PACMAN (BC+DAgger);
  dagger_master  DAgger for the master from its BC checkpoint on the DAgger
                 sub-policies: NMC (BC+DAgger);
  dagger_rl      the DAgger+RL rows at their paper row's environment-step
                 budget (pipeline.sh: 3 x RL_STEPS + MASTER_RL_STEPS for
                 NMC's RL and PACMAN's REINFORCE alike): the 4-round DAgger
                 runs alone use about that much, so these rows take one
                 DAgger round (dagger1_*) and give RL the rest of each
                 model's budget (the sub-policies' round against their three
                 runs, a third each, in the chain exit-room -> find-room ->
                 find-object; the master's against the master's run on them;
                 PACMAN's against its REINFORCE), RL seed 1 and the study's
                 RL settings: NMC (BC+DAgger+A3C), PACMAN
                 (BC+DAgger+REINFORCE); then RL seeds 2..RL_SEEDS (default
                 3) of the master and PACMAN, as the paper rows' ("... seed
                 2"), and both "+ agent-view VQA" once that is trained;
  dagger_master_answer  the master's DAgger (MASTER_DAGGER_SETS) with
                 answer_after_find_object: after a find-object call that
                 stopped in the target's room the label is answer, not the
                 planner's find-object again: NMC (BC+DAgger, answer label);
  agent_view     the agent-view VQA: the study's fine-tuned agents (NMC
                 (BC+A3C), PACMAN (BC+REINFORCE)) and the random agent
                 answer every train and val question from its T-k spawns;
                 the VQA model is trained again (the study's settings) on
                 the expert's frames and the frames these episodes ended on,
                 and once more without the random agent's ("agents only";
                 AV_RANDOM=0 trains only that one); the study's rows and the
                 DAgger rows trained so far "+ agent-view VQA";
  select         every agent row so far (not random or oracle) again on val
                 (OUT/eval_val), and the best by T-30 + T-50 accuracy there
                 in OUT/best.json, with the `nmc models ship` line that
                 ships it beside the paper rows.
Then the paired comparisons whose two rows are in the table, and
OUT/eval/table1.md.

Every job resumes; a finished one is skipped (study_driver.py), so that a
study's finished parts carried in git (results/paper/beyond/) need not run
again on a fresh machine. Two invocations with disjoint STEPS may run at
once (THREADS=1 each on two cores): Table 1's writers take turns.
DAGGER_SETS (sub-policies), PACMAN_DAGGER_SETS, MASTER_DAGGER_SETS,
MASTER_SETS, PACMAN_SETS and VQA_EPOCHS override the defaults; AV_RATIO=R
(default 0: all) caps the agent-view examples at R per expert example
(train vqa --agent-view-ratio); THREADS=N sets every command's threads.
HELD_OUT_TRAIN_HOUSES=N keeps val unseen for the selection: the agent-view
episodes come from train questions only, the agent-view VQA models pick their
epoch on the last N train houses (train vqa --set held_out_train_houses=N),
and select refuses any candidate whose VQA picked its epoch on val
(best_row.py --clean-val; the study's own VQA then needs pipeline.sh's
VQA_SETS=held_out_train_houses=N).
The RL budgets are those the study's runs recorded (pipeline.sh's RL_STEPS
and MASTER_RL_STEPS, read from rl/sub_find-object_bc_s1.ckpt.json and
rl/master.ckpt.json); RL_STEPS, MASTER_RL_STEPS and RL_SEEDS (default 3)
override them."""
import json
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import table1_io  # noqa: E402
from study_driver import (Call, Check, Compare, Dagger, Lazy, Note, Rl, Row, Run, Study,  # noqa: E402
                          When, slug, steps_of)

PARTS = ("dagger_sub", "dagger_pacman", "dagger_master", "dagger_rl", "dagger_master_answer", "agent_view",
         "select")
NEEDED = ("data/dataset.json", "cnn.ckpt", "vqa.ckpt", "master.ckpt", "subpolicies.ckpt", "pacman.ckpt",
          "rl/master.ckpt", "rl/sub_find-object_bc_s1.ckpt", "rl/pacman.ckpt", "eval/table1.json")
# The rows whose agent is the random or oracle one: not candidates on val.
NOT_CANDIDATES = ("random", "oracle")


def env(name, default=""):
    return os.environ.get(name) or default


def sets(name, default=""):
    return env(name, default).split()


def configured_steps(ckpt, var):
    """The env_steps a training run was asked for (its report's config)."""
    if not os.path.isfile(ckpt + ".json"):
        print(f"beyond: {ckpt}.json (the run's report, with its budget) is missing: give {var}", file=sys.stderr)
        sys.exit(2)
    with open(ckpt + ".json") as f:
        return json.load(f)["config"]["env_steps"]


def main(argv):
    if len(argv) not in (2, 3):
        sys.exit("usage: scripts/beyond.sh STUDY [OUT]")
    os.chdir(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    study = argv[1]
    out = argv[2] if len(argv) == 3 else f"{study}/beyond"
    nmc = env("NMC", "./build/release/apps/nmc/nmc")
    if not os.access(nmc, os.X_OK):
        sys.exit(print("beyond: build first (scripts/bootstrap.sh build)", file=sys.stderr) or 2)
    for f in NEEDED:
        if not os.path.exists(f"{study}/{f}"):
            sys.exit(print(f"beyond: {study}/{f} is missing: run scripts/pipeline.sh first", file=sys.stderr) or 2)
    steps = env("STEPS", " ".join(PARTS)).split()
    for s in steps:
        if s not in PARTS:
            sys.exit(print(f"beyond: STEPS: unknown step '{s}'", file=sys.stderr) or 2)
    os.makedirs(f"{out}/rl", exist_ok=True)
    os.makedirs(f"{out}/eval", exist_ok=True)

    threads = env("THREADS")
    st = Study("beyond", nmc, ["--data", f"{study}/data", "--cnn", f"{study}/cnn.ckpt"], f"{out}/eval",
               threads=["--threads", threads] if threads else [],
               bc_sets=[f"bc.threads={threads}"] if threads else [])
    th = st.threads  # each command's --threads
    run_threads = [f"threads={threads}"] if threads else []  # as a --set of train rl / train vqa
    if not os.path.isfile(st.table_path()):
        table1_io.save(st.table_path(), table1_io.load(f"{study}/eval/table1.json"))

    vqa = ["--vqa", f"{study}/vqa.ckpt"]
    sub_rl = f"{study}/rl/sub_find-object_bc_s1.ckpt"
    # The study's own RL budgets, as its runs recorded them (pipeline.sh's
    # RL_STEPS and MASTER_RL_STEPS), unless given.
    rl_steps = int(env("RL_STEPS") or configured_steps(f"{study}/rl/sub_find-object_bc_s1.ckpt", "RL_STEPS"))
    master_rl_steps = int(env("MASTER_RL_STEPS") or configured_steps(f"{study}/rl/master.ckpt", "MASTER_RL_STEPS"))
    budget = 3 * rl_steps + master_rl_steps
    seeds = range(2, int(env("RL_SEEDS", "3")) + 1)
    dagger_sets = sets("DAGGER_SETS")
    pacman_dagger_sets = sets("PACMAN_DAGGER_SETS")
    master_dagger_sets = sets("MASTER_DAGGER_SETS")
    master_sets = sets("MASTER_SETS", "episodes_per_update=8 lr=1e-4")
    pacman_sets = sets("PACMAN_SETS", "pacman_lr=1e-4")
    done = lambda ckpt: os.path.isfile(ckpt + ".json")  # noqa: E731
    nmc_row = lambda master, sub: ["--master", master, "--subpolicies", sub, "--model", "nmc"]  # noqa: E731
    pacman_row = lambda pacman: ["--pacman", pacman, "--model", "pacman"]  # noqa: E731

    # The DAgger rows trained so far "+ agent-view VQA", once that model is
    # trained; every part that trains either lists them.
    av_vqa = ["--vqa", f"{out}/vqa_agent_view.ckpt"]
    dagger_av_rows = When(lambda: done(f"{out}/vqa_agent_view.ckpt"), [
        When(lambda: done(f"{out}/dagger_master.ckpt"), [
            Row("NMC (BC+DAgger) + agent-view VQA",
                av_vqa + nmc_row(f"{out}/dagger_master.ckpt", f"{out}/dagger_subpolicies.ckpt"))]),
        When(lambda: done(f"{out}/dagger_pacman.ckpt"), [
            Row("PACMAN (BC+DAgger) + agent-view VQA", av_vqa + pacman_row(f"{out}/dagger_pacman.ckpt"))]),
        When(lambda: done(f"{out}/rl/master_dagger.ckpt"), [
            Row("NMC (BC+DAgger+A3C) + agent-view VQA",
                av_vqa + nmc_row(f"{out}/rl/master_dagger.ckpt", f"{out}/rl/sub_find-object_dagger.ckpt"))]),
        When(lambda: done(f"{out}/rl/pacman_dagger.ckpt"), [
            Row("PACMAN (BC+DAgger+REINFORCE) + agent-view VQA",
                av_vqa + pacman_row(f"{out}/rl/pacman_dagger.ckpt"))]),
        When(lambda: done(f"{out}/dagger_master_answer.ckpt"), [
            Row("NMC (BC+DAgger, answer label) + agent-view VQA",
                av_vqa + nmc_row(f"{out}/dagger_master_answer.ckpt", f"{out}/dagger_subpolicies.ckpt"))]),
    ])

    # dagger_rl: each DAgger round counts against its own model's RL: the
    # sub-policies' against the three sub-policy runs (a third each), the
    # master's against the master's run.
    sub_left = Lazy(lambda: rl_steps - steps_of(f"{out}/dagger1_subpolicies.ckpt") // 3)
    master_left = Lazy(lambda: master_rl_steps - steps_of(f"{out}/dagger1_master.ckpt"))
    pacman_left = Lazy(lambda: budget - steps_of(f"{out}/dagger1_pacman.ckpt"))
    sub_chain = []
    prev = f"{out}/dagger1_subpolicies.ckpt"
    for task in ("exit-room", "find-room", "find-object"):
        ckpt = f"{out}/rl/sub_{task}_dagger.ckpt"
        sub_chain.append(Rl(ckpt, ["--model", "subpolicies", "--task", task, "--init", prev,
                                   "--set", Lazy(lambda: f"env_steps={sub_left.get()}"), "seed=1"] + run_threads))
        prev = ckpt
    sub_dagger = prev  # the chain's last: find-object
    master_rl = lambda ckpt, seed: Rl(ckpt, [  # noqa: E731
        "--model", "master", "--init", f"{out}/dagger1_master.ckpt", "--subpolicies", sub_dagger] + vqa + [
        "--set", Lazy(lambda: f"env_steps={master_left.get()}"), f"seed={seed}"] + master_sets + run_threads)
    pacman_rl = lambda ckpt, seed: Rl(ckpt, [  # noqa: E731
        "--model", "pacman", "--init", f"{out}/dagger1_pacman.ckpt"] + vqa + [
        "--set", Lazy(lambda: f"env_steps={pacman_left.get()}"), f"seed={seed}"] + pacman_sets + run_threads)

    # agent_view: the agents' own episodes on train and val, then the two
    # VQA models (with and without the random agent's episodes).
    av_random = env("AV_RANDOM", "1") == "1"
    # HELD_OUT_TRAIN_HOUSES=N: val stays unseen for the selection (the
    # agent-view models train on train episodes and pick their epoch on the
    # last N train houses; the selection refuses a VQA that picked it on val).
    held_out = int(env("HELD_OUT_TRAIN_HOUSES", "0"))
    vqa_held_out = [f"held_out_train_houses={held_out}"] if held_out else []
    av_agents = {"NMC (BC+A3C)": ["--master", f"{study}/rl/master.ckpt", "--subpolicies", sub_rl, "--model", "nmc"],
                 "PACMAN (BC+REINFORCE)": ["--pacman", f"{study}/rl/pacman.ckpt", "--model", "pacman"],
                 "random": ["--model", "random"]}
    # (the traces are not needed once the models they train are there:
    # beyond_carry.sh carries the models, not these traces)
    traces_needed = lambda: not done(f"{out}/vqa_agent_view.ckpt") or (  # noqa: E731
        av_random and not done(f"{out}/vqa_agent_view_agents_only.ckpt"))
    traces = {"agents": [], "random": []}
    av_traces = []
    for split in ("train",) if held_out else ("train", "val"):
        d = f"{out}/agent_view_{split}"
        for label, agent in av_agents.items():
            path = f"{d}/traces_{slug(label)}.json"
            traces["random" if label == "random" else "agents"].append(path)
            av_traces.append(When(traces_needed, [Run(path, ["eval", "eqa"] + vqa + [
                "--split", split, "--out", d] + th + agent + ["--label", label])]))

    def vqa_model(ckpt, trace_files):  # train and evaluate one agent-view VQA model
        base = ckpt[:-len(".ckpt")]
        return [Run(ckpt + ".json", ["train", "vqa", "--out", ckpt, "--set", f"epochs={env('VQA_EPOCHS', '200')}"] +
                    vqa_held_out + run_threads + ["--agent-view-ratio", env("AV_RATIO", "0"), "--agent-traces"] + trace_files),
                Run(base + "_eval.json", ["eval", "vqa", "--checkpoint", ckpt, "--json", base + "_eval.json"],
                    stdout=base + "_eval.txt")]

    only = ["--vqa", f"{out}/vqa_agent_view_agents_only.ckpt"]
    agents_only = [
        *vqa_model(f"{out}/vqa_agent_view.ckpt", traces["agents"] + traces["random"]),
        *vqa_model(f"{out}/vqa_agent_view_agents_only.ckpt", traces["agents"]),
        Row("NMC (BC+A3C) + agent-view VQA (agents only)", only + nmc_row(f"{study}/rl/master.ckpt", sub_rl)),
        Row("PACMAN (BC+REINFORCE) + agent-view VQA (agents only)", only + pacman_row(f"{study}/rl/pacman.ckpt")),
        Row("random + agent-view VQA (agents only)", only + ["--model", "random"]),
        Row("oracle + agent-view VQA (agents only)", only + ["--model", "oracle"]),
    ]

    def select(s):  # every agent row so far on val; the best by T-30 + T-50 accuracy
        val = f"{out}/eval_val"
        os.makedirs(val, exist_ok=True)
        lines = ["\t".join(["NMC (BC+A3C)"] + vqa + nmc_row(f"{study}/rl/master.ckpt", sub_rl)),
                 "\t".join(["PACMAN (BC+REINFORCE)"] + vqa + pacman_row(f"{study}/rl/pacman.ckpt"))]
        rows_tsv = f"{out}/eval/rows.tsv"
        if os.path.isfile(rows_tsv):
            lines += [l.rstrip("\n") for l in open(rows_tsv)
                      if not any(l.startswith(a + " ") or l.startswith(a + "\t") for a in NOT_CANDIDATES)]
        with open(f"{val}/candidates.tsv", "w") as f:
            f.write("".join(l + "\n" for l in lines))
        for line in lines:
            label, *flags = line.split("\t")
            if s.have_row(label, f"{val}/table1.json"):
                continue
            s.nmc_run(["eval", "eqa"] + s.common + ["--split", "val", "--out", val] + th + flags + ["--label", label])
            s.say(f"val row '{label}'")
        with open(f"{out}/best.json.partial", "w") as f:
            rc = subprocess.run([sys.executable, "scripts/best_row.py"] + (["--clean-val"] if held_out else []) +
                                [f"{val}/table1.json", f"{val}/candidates.tsv", study], stdout=f).returncode
        if rc != 0:
            sys.exit(rc)
        os.replace(f"{out}/best.json.partial", f"{out}/best.json")
        with open(f"{out}/best.json") as f:
            best = json.load(f)
        print("beyond: best on val:", best["label"])
        print(best["ship"])

    parts = {
        "dagger_sub": ("DAgger: sub-policies", [
            Dagger(f"{out}/dagger_subpolicies.ckpt", ["--init", f"{study}/subpolicies.ckpt"], dagger_sets),
            Run(f"{out}/eval_subpolicies_dagger.json", ["eval", "subpolicies"] + th + [
                "--subpolicies", f"{out}/dagger_subpolicies.ckpt", "--label", "dagger",
                "--out", f"{out}/eval_subpolicies_dagger.json"], quiet=False),
            Row("NMC (BC+DAgger sub-policies)", vqa + nmc_row(f"{study}/master.ckpt", f"{out}/dagger_subpolicies.ckpt")),
        ]),
        "dagger_pacman": ("DAgger: PACMAN", [
            Dagger(f"{out}/dagger_pacman.ckpt", ["--model", "pacman", "--init", f"{study}/pacman.ckpt"],
                   pacman_dagger_sets),
            Row("PACMAN (BC+DAgger)", vqa + pacman_row(f"{out}/dagger_pacman.ckpt")),
        ]),
        "dagger_master": ("DAgger: the master, on the DAgger sub-policies", [
            Check(lambda: done(f"{out}/dagger_subpolicies.ckpt"), "dagger_master needs dagger_sub first"),
            Dagger(f"{out}/dagger_master.ckpt", ["--model", "master", "--init", f"{study}/master.ckpt",
                                                 "--subpolicies", f"{out}/dagger_subpolicies.ckpt"], master_dagger_sets),
            Row("NMC (BC+DAgger)", vqa + nmc_row(f"{out}/dagger_master.ckpt", f"{out}/dagger_subpolicies.ckpt")),
        ]),
        "dagger_rl": ("DAgger+RL at the paper rows' budget: one DAgger round, RL for the rest", [
            Dagger(f"{out}/dagger1_subpolicies.ckpt", ["--init", f"{study}/subpolicies.ckpt"],
                   ["iterations=1"] + dagger_sets),
            Dagger(f"{out}/dagger1_master.ckpt", ["--model", "master", "--init", f"{study}/master.ckpt",
                                                  "--subpolicies", f"{out}/dagger1_subpolicies.ckpt"],
                   ["iterations=1"] + master_dagger_sets),
            Dagger(f"{out}/dagger1_pacman.ckpt", ["--model", "pacman", "--init", f"{study}/pacman.ckpt"],
                   ["iterations=1"] + pacman_dagger_sets),
            Check(lambda: master_left.get() > 0, "the master's DAgger round used its whole RL budget"),
            Note(lambda: f"NMC RL after DAgger: 3 x {sub_left.get()} + {master_left.get()} env steps; "
                         f"PACMAN's: {pacman_left.get()}"),
            *sub_chain,
            master_rl(f"{out}/rl/master_dagger.ckpt", 1),
            pacman_rl(f"{out}/rl/pacman_dagger.ckpt", 1),
            Row("NMC (BC+DAgger+A3C)", vqa + nmc_row(f"{out}/rl/master_dagger.ckpt", sub_dagger)),
            Row("PACMAN (BC+DAgger+REINFORCE)", vqa + pacman_row(f"{out}/rl/pacman_dagger.ckpt")),
            # RL seeds 2..RL_SEEDS, as the paper rows' (pipeline.sh): the
            # master's and PACMAN's RL again from the same DAgger round, the
            # master on seed 1's sub-policies.
            *[job for seed in seeds for job in (
                master_rl(f"{out}/rl/master_dagger_s{seed}.ckpt", seed),
                pacman_rl(f"{out}/rl/pacman_dagger_s{seed}.ckpt", seed),
                Row(f"NMC (BC+DAgger+A3C) seed {seed}", vqa + nmc_row(f"{out}/rl/master_dagger_s{seed}.ckpt", sub_dagger)),
                Row(f"PACMAN (BC+DAgger+REINFORCE) seed {seed}", vqa + pacman_row(f"{out}/rl/pacman_dagger_s{seed}.ckpt")))],
            dagger_av_rows,
        ]),
        "dagger_master_answer": ("DAgger: the master, labelled answer after find-object in the target's room", [
            Check(lambda: done(f"{out}/dagger_subpolicies.ckpt"), "dagger_master_answer needs dagger_sub first"),
            Dagger(f"{out}/dagger_master_answer.ckpt", ["--model", "master", "--init", f"{study}/master.ckpt",
                                                        "--subpolicies", f"{out}/dagger_subpolicies.ckpt"],
                   ["answer_after_find_object=true"] + master_dagger_sets),
            Row("NMC (BC+DAgger, answer label)",
                vqa + nmc_row(f"{out}/dagger_master_answer.ckpt", f"{out}/dagger_subpolicies.ckpt")),
            dagger_av_rows,
        ]),
        "agent_view": ("agent-view VQA: the fine-tuned agents' (and the random agent's) own episodes on train and val", [
            *av_traces,
            *(agents_only if av_random else vqa_model(f"{out}/vqa_agent_view.ckpt", traces["agents"])),
            Row("NMC (BC) + agent-view VQA", av_vqa + nmc_row(f"{study}/master.ckpt", f"{study}/subpolicies.ckpt")),
            Row("NMC (BC+A3C) + agent-view VQA", av_vqa + nmc_row(f"{study}/rl/master.ckpt", sub_rl)),
            Row("PACMAN (BC) + agent-view VQA", av_vqa + pacman_row(f"{study}/pacman.ckpt")),
            Row("PACMAN (BC+REINFORCE) + agent-view VQA", av_vqa + pacman_row(f"{study}/rl/pacman.ckpt")),
            Row("random + agent-view VQA", av_vqa + ["--model", "random"]),
            Row("oracle + agent-view VQA", av_vqa + ["--model", "oracle"]),
            dagger_av_rows,
        ]),
        "select": ("the best row on validation (T-30 + T-50 accuracy): every agent row on val", [Call(select)]),
    }
    comparisons = [
        Compare("NMC (BC+DAgger sub-policies)", "NMC (BC)", "compare_dagger_sub"),
        Compare("NMC (BC+DAgger)", "NMC (BC)", "compare_dagger"),
        Compare("PACMAN (BC+DAgger)", "PACMAN (BC)", "compare_dagger_pacman"),
        Compare("NMC (BC+DAgger)", "PACMAN (BC+DAgger)", "compare_dagger_nmc_pacman"),
        Compare("NMC (BC+DAgger+A3C)", "NMC (BC+A3C)", "compare_dagger_rl"),
        Compare("PACMAN (BC+DAgger+REINFORCE)", "PACMAN (BC+REINFORCE)", "compare_dagger_rl_pacman"),
        Compare("NMC (BC+DAgger+A3C)", "PACMAN (BC+DAgger+REINFORCE)", "compare_dagger_rl_nmc_pacman"),
        *[c for seed in seeds for c in (  # the same RL seed on both sides
            Compare(f"NMC (BC+DAgger+A3C) seed {seed}", f"NMC (BC+A3C) seed {seed}", f"compare_dagger_rl_s{seed}"),
            Compare(f"PACMAN (BC+DAgger+REINFORCE) seed {seed}", f"PACMAN (BC+REINFORCE) seed {seed}",
                    f"compare_dagger_rl_pacman_s{seed}"))],
        Compare("NMC (BC+DAgger, answer label)", "NMC (BC+DAgger)", "compare_dagger_answer_label"),
        Compare("NMC (BC+DAgger+A3C) + agent-view VQA", "NMC (BC+A3C)", "compare_dagger_rl_av"),
        Compare("PACMAN (BC+DAgger+REINFORCE) + agent-view VQA", "PACMAN (BC+REINFORCE)", "compare_dagger_rl_pacman_av"),
        Compare("NMC (BC+DAgger) + agent-view VQA", "NMC (BC)", "compare_dagger_av"),
        Compare("PACMAN (BC+DAgger) + agent-view VQA", "PACMAN (BC)", "compare_dagger_pacman_av"),
        *[c for r in ("NMC (BC)", "NMC (BC+A3C)", "PACMAN (BC)", "PACMAN (BC+REINFORCE)", "random", "oracle") for c in (
            Compare(f"{r} + agent-view VQA", r, f"compare_av_{slug(r)}"),
            Compare(f"{r} + agent-view VQA", f"{r} + agent-view VQA (agents only)", f"compare_av_random_views_{slug(r)}"))],
    ]
    t0 = time.time()
    st.run([(p, *parts[p]) for p in PARTS if p in steps] +
           [("compare", "paired comparisons (those whose rows are in Table 1)", comparisons)])
    md = subprocess.run([sys.executable, "scripts/table1_compact.py", st.table_path()], capture_output=True, text=True)
    if md.returncode != 0:
        sys.exit(md.stderr or md.returncode)
    sys.stdout.write(md.stdout)
    with open(f"{out}/eval/table1.md", "w") as f:
        f.write(md.stdout)
    print()
    print(f"beyond: done in {int(time.time() - t0)} s; Table 1: {st.table_path()}")


if __name__ == "__main__":
    main(sys.argv)
