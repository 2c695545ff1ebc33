"""The trained agents from Python: NMC (master + sub-policies) and PACMAN
checkpoints, or the random and oracle (expert path) baselines, run on a
dataset's questions through the same executor as ``nmc eval eqa``. Imports
LibTorch (about a second), so ``import nmc`` does not import this module.

    import nmc.agents
    traces = nmc.agents.run("out/small/data", "nmc", models_dir="out/small",
                            question_ids=[3], ks=[30])
    traces[0]["answer"], traces[0]["truth"], traces[0]["subgoals"]

Each trace is a dict: question, truth, answer, top_answers, poses ([x, z,
heading] per step), actions, subgoals ([subgoal id, start, end] spans),
collisions, stopped, rewards, and the T-k spawn it started from.
"""

import os

from nmc import _agents

_FILES = {"cnn": "cnn.ckpt", "vqa": "vqa.ckpt", "master": "master.ckpt",
          "subpolicies": "subpolicies.ckpt", "pacman": "pacman.ckpt"}
# The agents the C++ registry knows (agent/registry.cc), with the checkpoints
# each needs.
_REGISTRY = {a["name"]: a for a in _agents.agents()}
MODELS = tuple(_REGISTRY)


def run(data, model="nmc", *, models_dir=None, cnn=None, vqa=None, master=None,
        subpolicies=None, pacman=None, split="test", question_ids=None, ks=None,
        executor=None, threads=2):
    """Runs ``model`` (a name in ``MODELS``: 'nmc', 'pacman', 'random',
    'oracle', 'forward', ...) on the EQA
    episodes of ``split`` in the dataset directory ``data``: the questions
    in ``question_ids`` (all if None), from the T-k spawns in ``ks`` (10,
    30, 50; all if None). Checkpoints are named as ``nmc eval eqa``'s
    flags; any not given is ``models_dir/<name>.ckpt``. ``executor``
    overrides executor settings (e.g. {'warm_start': 'none'}). Returns
    one trace dict per episode."""
    if model not in MODELS:
        raise ValueError(f"model: {model!r}: expected one of {', '.join(MODELS)}")
    paths = {"cnn": cnn, "vqa": vqa, "master": master, "subpolicies": subpolicies,
             "pacman": pacman}
    for name, p in paths.items():
        if p is None and models_dir is not None:
            paths[name] = os.path.join(models_dir, _FILES[name])
    needed = ["cnn", "vqa"] + list(_REGISTRY[model]["needs"])
    if model == "nmc" and (executor or {}).get("ideal_subpolicies"):
        needed.remove("subpolicies")
    for name in needed:
        if paths[name] is None:
            raise ValueError(f"{name}: give a checkpoint path or models_dir")
    return _agents.run(str(data), model, *(str(paths[n] or "") for n in _FILES),
                       split, list(question_ids or []), list(ks or []), executor, int(threads))
