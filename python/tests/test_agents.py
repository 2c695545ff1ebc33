"""The trained agents from Python (nmc.agents, LibTorch), on tiny models
trained for a few steps by the nmc binary: traces come back as dicts, the
same as `nmc eval eqa` writes, deterministically."""

import json
import subprocess
import sys

import pytest

import nmc


def test_import_of_nmc_does_not_load_libtorch():
    code = "import sys, nmc; print('nmc._agents' in sys.modules, 'torch' in str(open('/proc/self/maps').read()))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]


def test_nmc_agent_runs_on_chosen_questions(tiny_dir, tiny, models_dir):
    import nmc.agents

    q = tiny.questions("test")[0]
    traces = nmc.agents.run(tiny_dir, "nmc", models_dir=models_dir, question_ids=[q["id"]],
                            ks=[10, 30])
    assert [t["k"] for t in traces] == [10, 30]
    t = traces[0]
    assert t["question_id"] == q["id"] and t["truth"] == q["answer"]
    assert t["answer"] in tiny.answers
    assert len(t["poses"]) == len(t["actions"]) + 1 or len(t["poses"]) == len(t["actions"])
    assert t["subgoals"], "the master chose at least one subgoal"
    again = nmc.agents.run(tiny_dir, "nmc", models_dir=models_dir, question_ids=[q["id"]],
                           ks=[10, 30])
    assert json.dumps(again, sort_keys=True) == json.dumps(traces, sort_keys=True)


def test_oracle_needs_only_cnn_and_vqa(tiny_dir, models_dir):
    import nmc.agents

    traces = nmc.agents.run(tiny_dir, "oracle", cnn=f"{models_dir}/cnn.ckpt",
                            vqa=f"{models_dir}/vqa.ckpt", split="val", ks=[10])
    assert traces and all(t["agent"] == "oracle" for t in traces)


def test_every_registered_agent_is_offered_with_its_checkpoints(tiny_dir, models_dir):
    import nmc.agents

    assert set(nmc.agents.MODELS) >= {"nmc", "pacman", "random", "oracle", "forward"}
    # The one-file example agent of docs/architecture.md needs no policy.
    traces = nmc.agents.run(tiny_dir, "forward", cnn=f"{models_dir}/cnn.ckpt",
                            vqa=f"{models_dir}/vqa.ckpt", split="val", ks=[30])
    assert traces and all(t["agent"] == "forward" and t["stopped"] for t in traces)
    assert all(set(t["actions"]) <= {nmc.FORWARD} for t in traces)


def test_agent_bad_input(tiny_dir, models_dir, tmp_path):
    import nmc.agents

    with pytest.raises(ValueError, match="model"):
        nmc.agents.run(tiny_dir, "wizard", models_dir=models_dir)
    with pytest.raises(ValueError, match="master"):
        nmc.agents.run(tiny_dir, "nmc", cnn="a", vqa="b")
    with pytest.raises(ValueError, match="nowhere.ckpt"):
        nmc.agents.run(tiny_dir, "nmc", models_dir=models_dir,
                       master=str(tmp_path / "nowhere.ckpt"))
    with pytest.raises(ValueError, match="question_ids"):
        nmc.agents.run(tiny_dir, "oracle", models_dir=models_dir, question_ids=[10 ** 6])
    with pytest.raises(ValueError, match="ks"):
        nmc.agents.run(tiny_dir, "oracle", models_dir=models_dir, ks=[20])
    with pytest.raises(ValueError, match="warm_start|executor"):
        nmc.agents.run(tiny_dir, "nmc", models_dir=models_dir, executor={"warm_start": "hot"})
