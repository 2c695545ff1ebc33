"""The dataset and the task environments: the Gymnasium API, determinism,
reward and done on a hand-made house, the vector environment against
single environments, and bad input."""

import gc

import numpy as np
import pytest

import nmc


def test_dataset_questions_paths_and_vocabulary(tiny):
    qs = tiny.questions()
    assert len(qs) == len(tiny) > 0
    assert {q["split"] for q in qs} == {"train", "val", "test"}
    q = qs[0]
    assert q["answer"] in tiny.answers and q["answer_index"] == tiny.answers.index(q["answer"])
    assert [s["k"] for s in q["spawns"]] == [10, 30, 50]
    assert q["plan"][-1]["subgoal"] == "answer"
    poses, actions = tiny.expert_path(q["id"])
    assert poses.shape == (q["path_length"], 3) and actions[-1] == nmc.STOP
    ids, unknown = tiny.vocab.encode(q["text"])
    assert ids[0] == 1 and ids[-1] == 2 and unknown == []
    ids, unknown = tiny.vocab.encode("what colour is the zeppelin")
    assert 3 in ids and "zeppelin" in unknown
    assert tiny.house(q["house"]).name == q["house"]
    assert set(tiny.houses("test")) <= set(tiny.houses())


def test_eqa_env_follows_gymnasium_and_pays_the_answer(tiny):
    env = nmc.EqaEnv(tiny, split="train")
    assert env.action_space.n == 3 + len(env.answers)
    obs, info = env.reset(seed=3)
    assert env.observation_space.contains(obs)
    assert obs["question"].dtype == np.int32 and obs["question"][0] == 1
    assert info["k"] in (10, 30, 50) and info["answer"] in env.answers
    right = 3 + info["answer_index"]
    obs, reward, terminated, truncated, info2 = env.step(right)
    assert terminated and not truncated and info2["success"]
    assert reward == pytest.approx(1.0)
    with pytest.raises(ValueError, match="reset"):
        env.step(0)
    env.reset(options={"episode": 0})
    wrong = 3 + (env.task_set.episode_info(0)["answer_index"] + 1) % len(env.answers)
    _, reward, terminated, _, info3 = env.step(wrong)
    assert terminated and not info3["success"] and reward == 0.0


def test_eqa_env_truncates_after_max_actions(tiny):
    env = nmc.EqaEnv(tiny, split="val", max_actions=5)
    env.reset(seed=0)
    flags = [env.step(nmc.TURN_LEFT)[3] for _ in range(5)]
    assert flags == [False] * 4 + [True]


def test_reset_is_deterministic_given_a_seed(tiny):
    a, b = nmc.make("find-room", tiny, spawns="suitable-room"), nmc.make("find-room", tiny,
                                                                         spawns="suitable-room")
    for seed in (0, 1, 2):
        (oa, ia), (ob, ib) = a.reset(seed=seed), b.reset(seed=seed)
        assert ia == ib and np.array_equal(oa["rgb"], ob["rgb"])
        for act in (0, 1, 0, 2):
            ra, rb = a.step(act), b.step(act)
            assert ra[1] == rb[1] and np.array_equal(ra[0]["depth"], rb[0]["depth"])


def test_reset_options_pick_a_question(tiny):
    env = nmc.EqaEnv(tiny, split="test")
    q = tiny.questions("test")[0]
    _, info = env.reset(options={"question_id": q["id"], "k": 30})
    assert info["question_id"] == q["id"] and info["k"] == 30
    assert tuple(env.pose) == tuple(q["spawns"][1]["pose"])
    with pytest.raises(ValueError, match="question"):
        env.reset(options={"question_id": 10 ** 6})
    with pytest.raises(ValueError, match="options"):
        env.reset(options={"spawn": 1})


def test_exit_room_reward_and_done_on_a_hand_made_house(two_rooms):
    env = nmc.SubgoalEnv("exit-room", house=two_rooms,
                         goals=[{"subgoal": "exit-room", "start_room": 0}],
                         spawn_poses=[nmc.Pose(3.0, 1.5, 0)])
    obs, info = env.reset(seed=0)
    assert info["subgoal"] == "exit-room" and obs["subgoal"] == 0
    rewards = []
    for _ in range(3):  # east through the door at x = 4, to x = 4.5
        _, r, term, trunc, _ = env.step(nmc.FORWARD)
        rewards.append(r)
        assert not (term or trunc)
    # Progress to the door zone pays 0.02 a step (the zone begins at the door).
    assert rewards[:2] == pytest.approx([0.02, 0.02], abs=1e-6)
    assert two_rooms.room_at(env.pose.x, env.pose.z) == 1
    _, r, term, trunc, info = env.step(nmc.STOP)
    assert term and not trunc and info["success"] and r >= 1.0
    # Stopping in the start room: done, no success, no terminal reward.
    env.reset()
    _, r, term, _, info = env.step(nmc.STOP)
    assert term and not info["success"] and r == 0.0
    # Walking into the wall costs the collision penalty.
    wall = nmc.SubgoalEnv("exit-room", house=two_rooms,
                          goals=[{"subgoal": "exit-room", "start_room": 0}],
                          spawn_poses=[nmc.Pose(0.3, 1.5, 20)], max_actions=3)
    wall.reset(seed=0)
    _, r, _, _, info = wall.step(nmc.FORWARD)
    assert info["collided"] and r == pytest.approx(-0.02)
    wall.step(nmc.FORWARD)
    _, _, term, trunc, _ = wall.step(nmc.FORWARD)
    assert trunc and not term


def test_find_room_goal_on_a_hand_made_house_spawns_in_its_room(two_rooms):
    env = nmc.SubgoalEnv("find-room", house=two_rooms,
                         goals=[{"subgoal": "find-room[kitchen]", "start_room": 0}])
    for seed in range(5):
        env.reset(seed=seed)
        assert two_rooms.room_at(env.pose.x, env.pose.z) == 0
    with pytest.raises(ValueError, match="subgoal"):
        nmc.SubgoalEnv("find-room", house=two_rooms,
                       goals=[{"subgoal": "exit-room", "start_room": 0}])
    with pytest.raises(ValueError, match="bathroom|target|reach"):
        nmc.SubgoalEnv("find-room", house=two_rooms,
                       goals=[{"subgoal": "find-room[bathroom]", "start_room": 0}])


@pytest.mark.parametrize("task", ["eqa", "exit-room", "find-object"])
def test_vector_env_equals_single_envs_stepped_one_by_one(tiny, task):
    n, steps = 6, 30
    kw = {"split": "train", "max_actions": 7}
    vec = nmc.make_vec(task, tiny, num_envs=n, num_threads=2, **kw)
    singles = [nmc.make(task, tiny, **kw) for _ in range(n)]
    obs, _ = vec.reset(seed=11)
    # Environment i of the vector is seeded with derive_seed(seed, i): a
    # single one seeded so starts the same episode with the same frames.
    firsts = [s._env for s in singles]
    for i, e in enumerate(firsts):
        e.seed(nmc._core.derive_seed(11, i))
        single_obs = e.reset(-1)
        assert np.array_equal(single_obs["rgb"], obs["rgb"][i])
    rng = np.random.default_rng(5)
    done = [False] * n
    ended = 0
    for _ in range(steps):
        acts = rng.integers(0, 3, size=n)
        obs, reward, term, trunc, info = vec.step(acts)
        assert obs["rgb"].shape == (n, 64, 64, 3) and reward.dtype == np.float64
        assert term.dtype == np.bool_ and info["success"].dtype == np.bool_
        for i, e in enumerate(firsts):
            if done[i]:
                o = e.reset(-1)
                r, t, tr = 0.0, False, False
            else:
                o, r, t, tr, _ = e.step(int(acts[i]))
            done[i] = t or tr
            ended += done[i]
            assert reward[i] == r and term[i] == t and trunc[i] == tr
            assert np.array_equal(o["depth"], obs["depth"][i])
            assert np.array_equal(o["semantic"], obs["semantic"][i])
    assert ended > 0  # autoreset was exercised


def test_vector_env_arrays_are_fresh_each_step(tiny):
    vec = nmc.make_vec("exit-room", tiny, num_envs=4, num_threads=2)
    first, _ = vec.reset(seed=0)
    keep = first["rgb"].copy()
    for _ in range(3):
        vec.step(np.zeros(4, dtype=np.int64))
    del vec
    gc.collect()
    assert np.array_equal(first["rgb"], keep)


def test_vector_env_rejects_bad_actions(tiny):
    vec = nmc.make_vec("exit-room", tiny, num_envs=3, num_threads=1)
    vec.reset(seed=0)
    with pytest.raises(ValueError, match="integers"):
        vec.step(np.zeros(3, dtype=np.float32))
    with pytest.raises(ValueError, match="shape"):
        vec.step(np.zeros(4, dtype=np.int32))
    with pytest.raises(ValueError, match="actions\\[1\\]"):
        vec.step(np.array([0, 9, 0]))
    with pytest.raises(ValueError, match="integers"):
        vec.step("go")
    with pytest.raises(ValueError, match="num_envs"):
        nmc.make_vec("exit-room", tiny, num_envs=0)


def test_env_bad_input(tiny, tmp_path):
    with pytest.raises(ValueError, match="dataset.json|no such|missing"):
        nmc.EqaEnv(str(tmp_path / "nowhere"))
    with pytest.raises(ValueError, match="split"):
        nmc.EqaEnv(tiny, split="holdout")
    with pytest.raises(ValueError, match="task"):
        nmc.make("find-treasure", tiny)
    with pytest.raises(ValueError, match="spawns"):
        nmc.make("exit-room", tiny, spawns="anywhere")
    with pytest.raises(ValueError, match="rewards"):
        nmc.make("exit-room", tiny, rewards={"succes": 1})
    env = nmc.make("exit-room", tiny)
    env.reset(seed=0)
    for bad in (4, -1, 2.5, None):
        with pytest.raises(ValueError):
            env.step(bad)


# --- Hostile input found in review: each of these crashed, wrapped or gave
# the wrong exception before.

def test_huge_or_non_finite_positions_are_refused_not_crashes(two_rooms):
    world = nmc.World(two_rooms)
    assert not world.is_free(1e10, 0) and not world.is_free(float("inf"), 1.0)
    for bad in (nmc.Pose(1e10, 0, 0), nmc.Pose(float("inf"), 1.0, 0), nmc.Pose(float("nan"), 1, 0)):
        with pytest.raises(ValueError, match="pose"):
            nmc.Simulator(world).reset(bad)
        with pytest.raises(ValueError, match="start"):
            nmc.shortest_path(world, bad, nmc.Pose(1.0, 1.0, 0))
    with pytest.raises(ValueError, match="finite"):
        world.render(nmc.Pose(float("nan"), 0, 0))
    with pytest.raises(ValueError, match="spawns"):
        nmc.SubgoalEnv("exit-room", house=two_rooms, goals=[{"subgoal": "exit-room", "start_room": 0}],
                       spawn_poses=[nmc.Pose(float("inf"), 0, 0)])


def test_integers_are_range_checked_not_wrapped(tiny, two_rooms):
    env = nmc.make("exit-room", tiny)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="range"):
        env.step(2 ** 70)
    with pytest.raises(ValueError):
        env.step(np.True_)
    vec = nmc.make_vec("exit-room", tiny, num_envs=4, num_threads=1)
    with pytest.raises(ValueError, match="reset"):
        vec.step(np.zeros(4, dtype=np.int64))
    vec.reset(seed=0)
    with pytest.raises(ValueError, match="range"):
        vec.step(np.array([2 ** 32, 1, 2, 0], dtype=np.int64))
    with pytest.raises(ValueError, match="range"):
        vec.step(np.array([2 ** 64 - 1, 0, 0, 0], dtype=np.uint64))
    goal = {"subgoal": "find-room[kitchen]", "start_room": 2 ** 32}
    with pytest.raises(ValueError, match="start_room"):
        nmc.SubgoalEnv("find-room", house=two_rooms, goals=[goal], spawn_rooms=[0])
    for extra, match in (({"exit_room": 99}, "exit_room"), ({"object": -7}, "object"),
                         ({"colour": 1}, "unknown")):
        with pytest.raises(ValueError, match=match):
            nmc.SubgoalEnv("exit-room", house=two_rooms,
                           goals=[dict({"subgoal": "exit-room", "start_room": 0}, **extra)])
    for seed in (-1, 2 ** 64, 1.7, True):
        with pytest.raises(ValueError, match="seed"):
            env.reset(seed=seed)
    with pytest.raises(ValueError, match="num_envs"):
        nmc.make_vec("exit-room", tiny, num_envs=2.7)
    with pytest.raises(ValueError, match="question_id"):
        env.reset(options={"k": 10})


def test_wrong_types_give_type_errors_and_bad_values_value_errors(tiny, two_rooms, tmp_path):
    import pathlib

    with pytest.raises(TypeError):
        tiny.houses(5)
    with pytest.raises(TypeError):
        two_rooms.top_down_map(path=[1, 2])
    with pytest.raises(ValueError, match="rewards"):
        nmc.make("eqa", tiny, rewards=[1])
    with pytest.raises(ValueError, match="image_size"):
        nmc.make("eqa", tiny, image_size=4)
    with pytest.raises(ValueError, match="spawns|suitable-room"):
        nmc.make_vec("eqa", tiny, spawns="suitable-room")
    far = two_rooms.to_json()
    far["rooms"][0]["cell"] = [-1e5, 0, 4, 3]
    with pytest.raises(ValueError, match="rooms"):
        nmc.House.from_json(far)
    p = pathlib.Path(tmp_path) / "h.json"
    two_rooms.save(p)
    assert nmc.House.load(p).to_json() == two_rooms.to_json()


def test_spaces_sample_what_they_contain(tiny):
    for task in ("eqa", "find-object"):
        env = nmc.make(task, tiny, outputs=("rgb", "depth", "semantic", "instance"))
        s = env.observation_space.sample()
        assert env.observation_space.contains(s)
        assert not env.action_space.contains(True) and not env.action_space.contains(1.0)
        assert env.action_space.contains(np.int64(1))


def test_one_vector_env_stepped_from_several_threads_stays_consistent(tiny):
    import threading

    vec = nmc.make_vec("find-room", tiny, num_envs=8, num_threads=2)
    vec.reset(seed=0)
    errors = []

    def work():
        try:
            for _ in range(20):
                obs, *_ = vec.step(np.ones(8, dtype=np.int32))
                assert obs["rgb"].shape == (8, 64, 64, 3)
        except Exception as e:  # noqa: BLE001 - reported below
            errors.append(e)

    threads = [threading.Thread(target=work) for _ in range(3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == []


INFO_KEYS = {"success", "collided", "distance_m", "answer_given", "episode_id"}


def test_info_keys_are_the_same_from_reset_and_step_single_and_vector(tiny):
    env = nmc.make("find-room", tiny)
    _, info = env.reset(seed=1)
    assert INFO_KEYS <= set(info) and info["answer_given"] == -1
    _, _, _, _, info = env.step(nmc.FORWARD)
    assert set(info) == INFO_KEYS
    vec = nmc.make_vec("find-room", tiny, num_envs=3, num_threads=1)
    _, vinfo = vec.reset(seed=1)
    assert set(vinfo) == INFO_KEYS and vinfo["distance_m"].shape == (3,)
    _, _, _, _, vinfo = vec.step(np.zeros(3, dtype=np.int64))
    assert set(vinfo) == INFO_KEYS | {"episode", "_episode"}
    assert vinfo["distance_m"].dtype == np.float64 and vinfo["episode_id"].dtype == np.int32


def test_episode_statistics_have_gymnasiums_shape(tiny):
    env = nmc.EqaEnv(tiny, split="train", max_actions=4)
    env.reset(seed=0)
    total = 0.0
    for _ in range(4):
        _, r, term, trunc, info = env.step(nmc.TURN_LEFT)
        total += r
    assert trunc and info["episode"]["l"] == 4 and info["episode"]["r"] == pytest.approx(total)
    n = 3
    vec = nmc.make_vec("eqa", tiny, num_envs=n, num_threads=1, max_actions=3)
    vec.reset(seed=0)
    returns = np.zeros(n)
    for step in range(7):  # two episodes of 3 moves, the autoreset step between
        _, r, term, trunc, info = vec.step(np.full(n, nmc.TURN_RIGHT))
        if step != 3:
            returns += r
        ended = term | trunc
        assert np.array_equal(info["_episode"], ended)
        if step in (2, 6):
            assert ended.all() and (info["episode"]["l"] == 3).all()
            assert np.allclose(info["episode"]["r"], returns)
            returns[:] = 0
        else:
            assert not ended.any() and (info["episode"]["l"] == 0).all()


def test_png_writer_and_semantic_names(two_rooms, tmp_path):
    sim = nmc.Simulator(two_rooms)
    obs, info = sim.reset(nmc.Pose(2.0, 1.5, 0))
    assert info == {"collided": False, "stopped": False}
    png = nmc.png_bytes(obs["rgb"])
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    nmc.save_png(tmp_path / "f.png", obs["semantic"])
    assert (tmp_path / "f.png").read_bytes()[:4] == b"\x89PNG"
    with pytest.raises(ValueError, match="uint8"):
        nmc.save_png(tmp_path / "d.png", obs["depth"])
    with pytest.raises(ValueError, match="shape"):
        nmc.png_bytes(np.zeros((4, 4, 2), np.uint8))
    names = nmc.semantic_classes()
    assert names[:4] == ["nothing", "wall", "floor", "ceiling"]
    assert set(np.unique(obs["semantic"])) <= set(range(len(names)))


def test_dataset_repr_names_its_size(tiny):
    r = repr(tiny)
    assert r.startswith("<nmc.Dataset: ") and f"{len(tiny)} questions" in r


def test_to_gymnasium_says_what_is_missing():
    try:
        import gymnasium  # noqa: F401
    except ImportError:
        with pytest.raises(ImportError, match="pip install gymnasium"):
            nmc.spaces.to_gymnasium(nmc.spaces.Discrete(3))


def test_a_closed_env_refuses_to_reset_or_step(tiny):
    env = nmc.make("exit-room", tiny)
    env.reset(seed=0)
    env.close()
    env.close()  # twice is allowed
    with pytest.raises(ValueError, match="closed"):
        env.step(0)
    with pytest.raises(ValueError, match="closed"):
        env.reset(seed=0)
    vec = nmc.make_vec("exit-room", tiny, num_envs=2, num_threads=1)
    vec.reset(seed=0)
    vec.close()
    with pytest.raises(ValueError, match="closed"):
        vec.step(np.zeros(2, np.int64))


def test_a_fifo_in_a_dataset_is_refused_not_read_for_ever(tiny_dir, tmp_path):
    # paths.bin as a FIFO: the shared reader refuses what is not a regular
    # file; a child process bounds the test if it hung instead.
    import os
    import shutil
    import subprocess
    import sys
    d = tmp_path / "fifo_data"
    shutil.copytree(tiny_dir, d)
    os.remove(d / "paths.bin")
    os.mkfifo(d / "paths.bin")
    code = ("import nmc, sys\n"
            "try:\n    nmc.Dataset.load(sys.argv[1])\nexcept ValueError as e:\n    print(e); sys.exit(3)\n")
    r = subprocess.run([sys.executable, "-c", code, str(d)], capture_output=True, text=True,
                       timeout=60, env=os.environ.copy())
    assert r.returncode == 3, r.stdout + r.stderr
    assert "paths.bin" in r.stdout and "not a regular file" in r.stdout, r.stdout
