"""Houses, worlds, rendering and the expert from Python."""

import gc
import os

import numpy as np
import pytest

import nmc
from conftest import two_rooms_json


def test_generate_is_deterministic_and_lists_rooms_and_objects():
    a, b = nmc.House.generate(7), nmc.House.generate(7)
    assert a.to_json() == b.to_json()
    assert a.to_json() != nmc.House.generate(8).to_json()
    assert len(a.rooms) >= 2 and len(a.objects) > 0
    assert a.rooms[0]["type"] in nmc.room_types()
    assert a.objects[0]["type"] in nmc.object_types()
    x0, z0, x1, z1 = a.bounds
    assert x1 > x0 and z1 > z0


def test_save_load_and_json_round_trip(tmp_path):
    h = nmc.House.generate(3)
    path = tmp_path / "h.json"
    h.save(str(path))
    assert nmc.House.load(str(path)).to_json() == h.to_json()
    assert nmc.House.from_json(h.to_json()).to_json() == h.to_json()


def test_hand_made_house(two_rooms):
    assert [r["type"] for r in two_rooms.rooms] == ["living_room", "kitchen"]
    assert two_rooms.room_at(2.0, 1.5) == 0 and two_rooms.room_at(6.0, 1.5) == 1
    m = two_rooms.top_down_map(pixels_per_m=20, margin_px=10)
    assert m.dtype == np.uint8 and m.shape == (3 * 20 + 20, 8 * 20 + 20, 3)


def test_frames_have_the_documented_shapes_and_dtypes(two_rooms):
    world = nmc.World(two_rooms, agent={"image_size": 48})
    f = world.render(nmc.Pose(2.0, 0.5, 0))
    assert f["rgb"].shape == (48, 48, 3) and f["rgb"].dtype == np.uint8
    assert f["depth"].shape == (48, 48) and f["depth"].dtype == np.float32
    assert f["semantic"].dtype == np.uint8 and f["instance"].dtype == np.uint16
    # Facing east from x = 2 beside the door, the wall (x = 3.925) is 1.925 m away.
    assert 1.5 < f["depth"][24, 24] < 2.5


def test_poses_outside_the_house_are_value_errors_not_aborts_or_hangs(two_rooms):
    # Embree aborted the interpreter on x = 1e20; a far map dot hung the
    # fill loop. Both are now refused where the pose enters (docs/reliability.md).
    world = nmc.World(two_rooms)
    for pose in (nmc.Pose(1e20, 1, 0), nmc.Pose(float("nan"), 1, 0), nmc.Pose(2, 1.5, 99)):
        with pytest.raises(ValueError, match="pose"):
            world.render(pose)
    with pytest.raises(ValueError, match="path point 0"):
        two_rooms.top_down_map(path=[nmc.Pose(53687090.625, 1, 0)])


def test_simulator_steps_with_the_dynamics_and_renders_deterministically(two_rooms):
    sim = nmc.Simulator(two_rooms)
    first, _ = sim.reset(nmc.Pose(2.0, 1.5, 0))
    obs, info = sim.step(nmc.FORWARD)
    assert sim.pose.x == pytest.approx(2.5) and not info["collided"]
    again, _ = nmc.Simulator(two_rooms).reset(nmc.Pose(2.0, 1.5, 0))
    assert np.array_equal(first["rgb"], again["rgb"])
    assert not np.array_equal(first["rgb"], obs["rgb"])
    assert set(obs) == {"rgb", "depth", "semantic"}


def test_arrays_stay_valid_after_the_simulator_is_gone(two_rooms):
    sim = nmc.Simulator(nmc.World(two_rooms))
    obs, info = sim.reset(nmc.Pose(2.0, 1.5, 0))
    copy = obs["rgb"].copy()
    del sim
    gc.collect()
    _ = [nmc.Simulator(two_rooms).reset(nmc.Pose(1.0, 1.0, 5)) for _ in range(3)]
    assert np.array_equal(obs["rgb"], copy)
    # Not a view into something else: the array owns its frame via a capsule.
    assert obs["rgb"].base is not None and obs["rgb"].flags.c_contiguous


def test_expert_path_replays_with_the_simulator(two_rooms):
    world = nmc.World(two_rooms)
    start, goal = nmc.Pose(1.0, 1.5, 20), nmc.Pose(7.0, 1.5, 0)
    poses, actions = nmc.shortest_path(world, start, goal)
    assert actions[-1] == nmc.STOP and len(poses) == len(actions)
    pose = start
    for i, a in enumerate(actions[:-1]):
        pose, _ = world.step(pose, int(a))
        assert tuple(pose) == pytest.approx(tuple(poses[i + 1]))
    assert abs(pose.x - 7.0) < 0.3 and pose.heading == 0


def test_no_path_to_a_goal_inside_a_wall(two_rooms):
    world = nmc.World(two_rooms)
    assert nmc.shortest_path(world, nmc.Pose(1.0, 1.5, 0), nmc.Pose(4.0, 0.3, 0),
                             radius_m=0.05) is None


def test_a_house_whose_rooms_are_not_all_reachable_is_refused():
    j = two_rooms_json()
    j["doors"] = []
    with pytest.raises(ValueError, match="doors"):
        nmc.House.from_json(j)


def test_bad_input_raises_value_error(tmp_path, two_rooms):
    with pytest.raises(ValueError, match="missing.json"):
        nmc.House.load(str(tmp_path / "missing.json"))
    bad = two_rooms_json()
    bad["rooms"][1]["type"] = "dungeon"
    with pytest.raises(ValueError, match="dungeon"):
        nmc.House.from_json(bad)
    with pytest.raises(ValueError, match="max_rooms|unknown"):
        nmc.House.generate(1, {"no_such_setting": 3})
    sim = nmc.Simulator(two_rooms)
    with pytest.raises(ValueError, match="reset"):
        sim.step(nmc.FORWARD)
    with pytest.raises(ValueError, match="free"):
        sim.reset(nmc.Pose(4.0, 0.0, 0))  # inside a wall
    sim.reset(nmc.Pose(2.0, 1.5, 0))
    for bad_action in (7, -1, 1.5, "forward", True):
        with pytest.raises(ValueError):
            sim.step(bad_action)
    with pytest.raises(ValueError, match="outputs"):
        nmc.Simulator(two_rooms, outputs=["colour"])
    with pytest.raises(ValueError, match="world"):
        nmc.Simulator("not a house")
    with pytest.raises(ValueError, match="heading"):
        nmc.World(two_rooms).render(nmc.Pose(2.0, 1.5, 400))
    with pytest.raises(TypeError):
        nmc.World(two_rooms).render("pose")


def test_the_docs_semantic_table_matches_the_renderer():
    doc = open(os.path.join(os.path.dirname(__file__), "..", "..", "docs", "python.md")).read()
    pairs = {}
    for line in doc.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 6 and cells[0].isdigit():
            for i in range(0, 6, 2):
                if cells[i]:
                    pairs[int(cells[i])] = cells[i + 1]
    names = nmc.semantic_classes()
    assert pairs == {i: name.replace("_", " ") for i, name in enumerate(names)}
