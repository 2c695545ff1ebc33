"""The trained agents from Python (nmc.agents, LibTorch), on tiny models
trained for a few steps by the nmc binary: traces come back as dicts, the
same as `nmc eval eqa` writes, deterministically."""

import json
import os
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


SHIPPED = os.path.join(os.path.dirname(__file__), "..", "..", "models")


@pytest.fixture(scope="session")
def unseen_dir(tmp_path_factory):
    """A dataset of houses the shipped models never saw (generator seeds far
    from every preset's), with its own, smaller vocabulary."""
    d = tmp_path_factory.mktemp("unseen") / "data"
    nmc.Dataset.build(str(d), "tiny", {"train_houses": 1, "val_houses": 1, "test_houses": 2,
                                       "max_questions_per_house": 3, "num_threads": 2,
                                       "first_seed": 7770001})
    return str(d)


def test_shipped_rows_run_on_houses_they_never_saw(unseen_dir):
    import nmc.agents

    data = nmc.Dataset.load(unseen_dir)
    q = data.questions("test")[0]
    for row in ("best", "nmc", "pacman"):
        files = nmc.agents.shipped(SHIPPED, row)
        assert os.path.isfile(files["cnn"]) and files["label"]
        traces = nmc.agents.run(unseen_dir, row, models_dir=SHIPPED, question_ids=[q["id"]],
                                ks=[10])
        assert len(traces) == 1 and traces[0]["truth"] == q["answer"], row
        assert traces[0]["agent"] == files["agent"]
    # The best row answers with its own VQA model.
    assert nmc.agents.shipped(SHIPPED, "best")["vqa"].endswith("best_vqa.ckpt")
    with pytest.raises(ValueError, match="expected best, nmc, pacman"):
        nmc.agents.shipped(SHIPPED, "wizard")
    with pytest.raises(ValueError, match="manifest.json"):
        nmc.agents.run(unseen_dir, "best", models_dir=str(os.path.dirname(unseen_dir)))
