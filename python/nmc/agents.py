"""The trained agents from Python: NMC (master + sub-policies) and PACMAN
checkpoints, or the random and oracle (expert path) baselines, run on a
dataset's questions through the same executor as ``nmc eval eqa``. Imports
LibTorch (about a second), so ``import nmc`` does not import this module.

    import nmc.agents
    # the shipped rows (models/, or an installed copy) on any dataset
    traces = nmc.agents.run("data/mine", "best", models_dir="models", ks=[30])
    # a study's own checkpoints, by the names the pipeline gives them
    traces = nmc.agents.run("data/small", "nmc", models_dir="out/small",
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
# The rows a shipped models directory (one with manifest.json, as `nmc
# models ship` writes) holds: the best row on validation, NMC (BC+A3C),
# PACMAN (BC+REINFORCE), NMC (BC) and PACMAN (BC).
SHIPPED_ROWS = ("best", "nmc", "pacman", "nmc_bc", "pacman_bc")


def shipped(models_dir, row="nmc"):
    """The files of a shipped row (one of ``SHIPPED_ROWS``) as the manifest
    of ``models_dir`` names them: a dict with label, agent, cnn, vqa,
    master, subpolicies and pacman ('' where the row needs none). Every
    file's size and checksum are checked against the manifest."""
    return _agents.shipped(str(models_dir), row)


def run(data, model="nmc", *, models_dir=None, cnn=None, vqa=None, master=None,
        subpolicies=None, pacman=None, split="test", question_ids=None, ks=None,
        executor=None, threads=2):
    """Runs ``model`` on the EQA episodes of ``split`` in the dataset
    directory ``data``: the questions in ``question_ids`` (all if None),
    from the T-k spawns in ``ks`` (10, 30, 50; all if None). ``model`` is a
    registered agent (``MODELS``: 'nmc', 'pacman', 'random', 'oracle',
    'forward', ...) or, with a shipped ``models_dir`` (``nmc models ship``;
    the repository's ``models/``), one of its rows (``SHIPPED_ROWS``:
    'best', 'nmc', 'pacman', ...), whose files its manifest names. The
    shipped models run on any dataset whose questions use words they know.
    Otherwise checkpoints are named as ``nmc eval eqa``'s flags; any not
    given is ``models_dir/<name>.ckpt``. ``executor`` overrides executor
    settings (e.g. {'warm_start': 'none'}). Returns one trace dict per
    episode."""
    paths = {"cnn": cnn, "vqa": vqa, "master": master, "subpolicies": subpolicies,
             "pacman": pacman}
    agent = model
    if models_dir is not None and os.path.isfile(os.path.join(models_dir, "manifest.json")):
        if model not in SHIPPED_ROWS and model not in MODELS:
            raise ValueError(f"model: {model!r}: expected one of "
                             f"{', '.join(dict.fromkeys(SHIPPED_ROWS + MODELS))}")
        files = shipped(models_dir, model if model in SHIPPED_ROWS else "nmc")
        if model in SHIPPED_ROWS:
            agent = files["agent"]
        for name in paths:
            if paths[name] is None and files[name]:
                paths[name] = files[name]
    elif model not in MODELS:
        raise ValueError(f"model: {model!r}: expected one of {', '.join(MODELS)}"
                         + (f" (the shipped rows {', '.join(SHIPPED_ROWS)} need a models_dir "
                            "with manifest.json)" if model in SHIPPED_ROWS else ""))
    elif models_dir is not None:
        for name, p in paths.items():
            if p is None:
                paths[name] = os.path.join(models_dir, _FILES[name])
    needed = ["cnn", "vqa"] + list(_REGISTRY[agent]["needs"])
    if agent == "nmc" and (executor or {}).get("ideal_subpolicies"):
        needed.remove("subpolicies")
    for name in needed:
        if paths[name] is None:
            raise ValueError(f"{name}: give a checkpoint path or models_dir")
    return _agents.run(str(data), agent, *(str(paths[n] or "") for n in _FILES),
                       split, list(question_ids or []), list(ks or []), executor, int(threads))
