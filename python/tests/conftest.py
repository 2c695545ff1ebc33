"""Fixtures: a hand-made two-room house, a tiny dataset built once per
session (3 / 1 / 1 houses, a few seconds), and tiny trained models made with
the nmc binary (NMC_BIN, set by ctest) for the agents' tests."""

import json
import os
import subprocess

import pytest

import nmc


def two_rooms_json():
    """Living room 0 {0,0,4,3}, kitchen 1 {4,0,8,3}, a door on x = 4 with z
    in [1, 2] (sim/test_houses.h's TwoRooms)."""
    return {
        "format": "nmc-house", "version": 1, "name": "two_rooms", "seed": 0,
        "wall_height_m": 2.7, "wall_thickness_m": 0.15, "door_height_m": 2.1,
        "railing_height_m": 1.0,
        "rooms": [{"type": "living_room", "cell": [0, 0, 4, 3]},
                  {"type": "kitchen", "cell": [4, 0, 8, 3]}],
        "doors": [{"rooms": [0, 1], "segment": [4, 1, 4, 2]}],
        "objects": [],
    }


@pytest.fixture(scope="session")
def two_rooms():
    return nmc.House.from_json(two_rooms_json())


@pytest.fixture(scope="session")
def tiny_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("data") / "tiny"
    nmc.Dataset.build(str(d), "tiny", {"train_houses": 3, "val_houses": 1, "test_houses": 1,
                                       "max_questions_per_house": 3, "num_threads": 2})
    return str(d)


@pytest.fixture(scope="session")
def tiny(tiny_dir):
    return nmc.Dataset.load(tiny_dir)


@pytest.fixture(scope="session")
def models_dir(tiny_dir, tmp_path_factory):
    """CNN, VQA, master and sub-policies trained for a few steps: enough to
    load and run, not to be good."""
    binary = os.environ.get("NMC_BIN")
    if not binary or not os.path.exists(binary):
        pytest.fail("NMC_BIN must name the nmc binary (ctest sets it)")
    out = tmp_path_factory.mktemp("models")

    def nmc_cmd(*args):
        subprocess.run([binary, *args], check=True, capture_output=True)

    nmc_cmd("train", "cnn", "--data", tiny_dir, "--out", str(out / "cnn.ckpt"),
            "--set", "steps=20", "batch=8", "eval_every=20", "eval_batches=1",
            "checkpoint_every=20")
    nmc_cmd("train", "vqa", "--data", tiny_dir, "--cnn", str(out / "cnn.ckpt"),
            "--out", str(out / "vqa.ckpt"), "--set", "epochs=1")
    for model in ("master", "subpolicies"):
        nmc_cmd("train", "bc", "--model", model, "--data", tiny_dir, "--cnn",
                str(out / "cnn.ckpt"), "--out", str(out / f"{model}.ckpt"), "--set", "epochs=1")
    return str(out)
