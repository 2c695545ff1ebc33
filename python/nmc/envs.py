"""Task environments with Gymnasium's conventions over NMC's task layer
(src/nmc/task/task_env.h): the same episodes, rewards and success tests as
training and evaluation.

* ``reset(seed=None, options=None) -> (obs, info)``;
  ``step(action) -> (obs, reward, terminated, truncated, info)``.
* Observations are dicts of NumPy arrays: the frames asked for (``rgb``
  (H, W, 3) uint8, ``depth`` (H, W) float32 metres, ``semantic`` (H, W)
  uint8 class, ``instance`` (H, W) uint16) and the task's input: EQA's
  ``question`` (token ids, <NULL>-padded int32), a sub-policy task's
  ``subgoal`` (its id; ``info["subgoal"]`` names it).
* EQA's actions: 0 forward, 1 turn-left, 2 turn-right, and 3 + a: stop and
  answer ``answers[a]`` (paid ``rewards['success']`` if right; ``info``
  then holds ``answer_given`` and ``success``). Navigation earns the shaped
  progress reward minus collision penalties. ``truncated`` after
  ``max_actions`` moves (EQA: 100).
* Sub-policy tasks (``exit-room``, ``find-room``, ``find-object``): actions
  0-3 with 3 = stop; ``terminated`` on stop, with ``info["success"]``
  the paper's success test; ``truncated`` after 50 moves.
* ``info`` has the same keys from ``reset`` and ``step``, in single and
  vector environments (there as arrays of shape (num_envs,)):
  ``success`` (bool), ``collided`` (bool), ``distance_m`` (geodesic metres
  to the target), ``answer_given`` (EQA: the answer's index when the agent
  answered, else -1) and ``episode_id`` (the task set's episode: see
  ``episode_info``). A single environment's ``reset`` adds that episode's
  description (house, question, subgoal, ...).
* Episode statistics in the shape of Gymnasium's RecordEpisodeStatistics:
  on the step an episode ends, ``info["episode"] = {"r": return, "l":
  length, "t": seconds}``; a vector environment always has
  ``info["episode"]`` (arrays, zero where no episode ended) and the mask
  ``info["_episode"]``.
* :class:`VectorEnv` steps a batch across C++ threads with the GIL
  released, with Gymnasium's next-step autoreset: the step after an episode
  ended resets that environment (reward 0) and returns its first
  observation. Its arrays are fresh each step (they never change later).
* ``action_space.sample()`` draws the stop/answer actions too (EQA: 3 + a
  for every answer), so a uniformly random policy mostly stops at once; the
  random agent of Table 1 moves with ``rng.integers(0, 3)`` (forward, left,
  right) and answers at the action cap.

Frames returned by single environments share memory with nothing but
themselves: they stay valid after the environment is gone.
"""

import os
import time

import numpy as np

from nmc import _core, spaces

DEFAULT_OUTPUTS = ("rgb", "depth", "semantic")
SUBGOAL_TASKS = ("exit-room", "find-room", "find-object")


def _dataset(dataset):
    if isinstance(dataset, _core.Dataset):
        return dataset
    if isinstance(dataset, (str, os.PathLike)):
        return _core.Dataset.load(dataset)
    raise TypeError(f"dataset: expected a path or an nmc.Dataset, got {type(dataset).__name__}")


def _frame_spaces(outputs, size):
    lim = {"rgb": (0, 255, (size, size, 3), np.uint8),
           "depth": (0.0, np.inf, (size, size), np.float32),
           "semantic": (0, 255, (size, size), np.uint8),
           "instance": (0, 65535, (size, size), np.uint16)}
    return {k: spaces.Box(*lim[k]) for k in outputs}


def _observation_space(task_set, outputs):
    d = _frame_spaces(outputs, task_set.image_size)
    if task_set.task == "eqa":
        d["question"] = spaces.Box(0, max(task_set.vocab_size - 1, 0), (task_set.max_tokens,),
                                   np.int32)
    else:
        d["subgoal"] = spaces.Discrete(_core.NUM_SUBGOALS)
    return spaces.Dict(d)


def _entropy_seed():
    return int(np.random.SeedSequence().entropy % (2 ** 63))


def _int(value, name, lo=None, hi=None):
    """`value` as an int (Python or NumPy integer, not bool or float) in
    [lo, hi], else ValueError naming `name`."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{name}: {value!r}: expected an integer")
    v = int(value)
    if (lo is not None and v < lo) or (hi is not None and v > hi):
        raise ValueError(f"{name}: {v}: expected an integer in [{lo}, {hi}]")
    return v


def _seed(seed):
    return _int(seed, "seed", 0, 2 ** 64 - 1)


class TaskEnv:
    """One agent in one task; see the module's documentation."""

    metadata = {"render_modes": ["rgb_array"]}

    def __init__(self, task_set, outputs=DEFAULT_OUTPUTS, rewards=None, max_actions=0,
                 render_mode=None):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode: {render_mode!r}: expected None or 'rgb_array'")
        self.task_set = task_set
        self.outputs = tuple(outputs)
        self.render_mode = render_mode
        self._env = _core.TaskEnv(task_set, list(self.outputs), rewards, max_actions)
        self.action_space = spaces.Discrete(task_set.num_actions)
        self.observation_space = _observation_space(task_set, self.outputs)
        self._seeded = False
        self._last = None

    @property
    def answers(self):
        """EQA: answer a is action 3 + a."""
        return self.task_set.answers

    @property
    def num_episodes(self):
        return self.task_set.num_episodes

    def reset(self, seed=None, options=None):
        """Starts an episode. ``seed`` reseeds the environment's stream;
        ``options`` may pick the episode: ``{"episode": i}`` or, for
        dataset tasks, ``{"question_id": q, "k": 30}`` (``k`` EQA only)."""
        self._check_open("reset")
        if seed is not None:
            seed = _seed(seed)
            self._env.seed(seed)
            self.action_space.seed(seed)
            self._seeded = True
        elif not self._seeded:
            self._env.seed(_entropy_seed())
            self._seeded = True
        episode = -1
        options = options or {}
        unknown = set(options) - {"episode", "question_id", "k"}
        if unknown:
            raise ValueError(f"options: unknown key(s) {sorted(unknown)}; expected episode, "
                             "question_id, k")
        if "episode" in options:
            if len(options) > 1:
                raise ValueError("options: 'episode' names the episode alone")
            episode = _int(options["episode"], "options['episode']", 0,
                           self.task_set.num_episodes - 1)
        elif "question_id" in options:
            k = options.get("k", -1)
            if k != -1 and self.task_set.task != "eqa":
                raise ValueError("options: 'k' (the T-k spawn) is for the EQA task")
            episode = self.task_set.find_episode(
                _int(options["question_id"], "options['question_id']", -2 ** 31, 2 ** 31 - 1),
                _int(k, "options['k']", -1, 1000))
        elif "k" in options:
            raise ValueError("options: 'k' needs 'question_id'")
        obs = self._env.reset(episode)
        self._last = obs
        info = {"success": False, "collided": False, "distance_m": self._env.distance_m,
                "answer_given": -1}
        info.update(self.task_set.episode_info(self._env.episode))
        self._return, self._length, self._t0 = 0.0, 0, time.perf_counter()
        return obs, info

    def step(self, action):
        """Applies ``action``; returns (obs, reward, terminated, truncated,
        info) with the keys of the module's documentation."""
        self._check_open("step")
        obs, reward, terminated, truncated, info = self._env.step(action)
        self._last = obs
        self._return += reward
        self._length += 1
        if terminated or truncated:
            info["episode"] = {"r": self._return, "l": self._length,
                               "t": round(time.perf_counter() - self._t0, 6)}
        return obs, reward, terminated, truncated, info

    @property
    def pose(self):
        return self._env.pose

    def render(self):
        """The last observation's RGB frame (render_mode 'rgb_array')."""
        if self._last is None or "rgb" not in self._last:
            return None
        return self._last["rgb"]

    def close(self):
        """Releases the environment (its renderer and house); reset and
        step then raise. Closing twice is allowed."""
        self._env = None
        self._last = None

    def _check_open(self, what):
        if self._env is None:
            raise ValueError(f"{what}: the environment is closed")

    def __repr__(self):
        return (f"<nmc TaskEnv {self.task_set.task}: {self.num_episodes} episodes, "
                f"{self.action_space.n} actions>")


def EqaEnv(dataset, split="train", outputs=DEFAULT_OUTPUTS, rewards=None, max_actions=0,
           image_size=0, render_mode=None):
    """The EQA task over the questions of a dataset split (a path or an
    nmc.Dataset), from their T-10/30/50 spawns."""
    ts = _core.TaskSet.from_dataset(_dataset(dataset), split, "eqa", "expert", image_size)
    return TaskEnv(ts, outputs, rewards, max_actions, render_mode)


def _subgoal_set(task, dataset, house, split, spawns, goals, spawn_poses, spawn_rooms, agent,
                 image_size):
    if task not in SUBGOAL_TASKS:
        raise ValueError(f"task: {task!r}: expected one of {', '.join(SUBGOAL_TASKS)}")
    if (dataset is None) == (house is None):
        raise ValueError("give a dataset or a house (with goals), not both or neither")
    if dataset is not None:
        return _core.TaskSet.from_dataset(_dataset(dataset), split, task, spawns, image_size)
    if not goals:
        raise ValueError("goals: a house needs goals, e.g. [{'subgoal': 'exit-room', "
                         "'start_room': 0}]")
    if image_size:
        agent = dict(agent or {}, image_size=image_size)
    goals = list(goals)
    if spawn_poses is None and spawn_rooms is None:  # anywhere in the start room
        spawn_rooms = [int(g["start_room"]) for g in goals]
    return _core.TaskSet.from_goals(house, task, goals,
                                    list(spawn_poses or [_core.Pose()] * len(goals)),
                                    list(spawn_rooms or []), agent)


def SubgoalEnv(task, dataset=None, split="train", spawns="expert", outputs=DEFAULT_OUTPUTS,
               rewards=None, max_actions=0, image_size=0, house=None, goals=None,
               spawn_poses=None, spawn_rooms=None, agent=None, render_mode=None):
    """A sub-policy task: over a dataset split's plan steps (``spawns``
    'expert': where the expert began the step; 'suitable-room': anywhere in
    its start room), or on one house with explicit ``goals`` (dicts with
    ``subgoal`` e.g. 'find-room[kitchen]', ``start_room``, optional
    ``object``), each starting at ``spawn_poses[i]`` or anywhere in
    ``spawn_rooms[i]``."""
    ts = _subgoal_set(task, dataset, house, split, spawns, goals, spawn_poses, spawn_rooms, agent,
                      image_size)
    return TaskEnv(ts, outputs, rewards, max_actions, render_mode)


class VectorEnv:
    """``num_envs`` environments of one task stepped together across
    ``num_threads`` C++ threads (0: every core); see the module's
    documentation for autoreset. ``reset(seed)`` seeds environment i with a
    seed derived from (seed, i)."""

    metadata = {"autoreset_mode": "next-step"}

    def __init__(self, task_set, num_envs, outputs=DEFAULT_OUTPUTS, rewards=None,
                 max_actions=0, num_threads=0):
        self.task_set = task_set
        self.num_envs = _int(num_envs, "num_envs", 1, 65536)
        self.outputs = tuple(outputs)
        self._vec = _core.VectorTaskEnv(task_set, self.num_envs, list(self.outputs), rewards,
                                        max_actions, num_threads)
        self.single_action_space = spaces.Discrete(task_set.num_actions)
        self.single_observation_space = _observation_space(task_set, self.outputs)
        self.action_space = spaces.MultiDiscrete([task_set.num_actions] * self.num_envs)
        self.observation_space = spaces.Dict({
            k: spaces.Box(s.low.flat[0], s.high.flat[0], (self.num_envs,) + s.shape, s.dtype)
            if isinstance(s, spaces.Box) else spaces.MultiDiscrete([s.n] * self.num_envs)
            for k, s in self.single_observation_space.spaces.items()})

    def reset(self, seed=None, options=None):
        if options:
            raise ValueError("options: a VectorEnv draws its episodes from its seed")
        if self._vec is None:
            raise ValueError("reset: the environment is closed")
        seed = _entropy_seed() if seed is None else _seed(seed)
        self.action_space.seed(seed)
        obs, _, _, _, info = self._vec.reset(seed)
        n = self.num_envs
        self._return = np.zeros(n)
        self._length = np.zeros(n, np.int64)
        self._t0 = np.full(n, time.perf_counter())
        self._ended = np.zeros(n, bool)  # the next step of these resets them
        return obs, info

    def step(self, actions):
        """``actions``: an integer array of shape (num_envs,). Returns (obs,
        reward float64, terminated bool, truncated bool, info): arrays with
        the keys of the module's documentation, and the episode statistics
        ``info["episode"]`` with the mask ``info["_episode"]``."""
        if self._vec is None:
            raise ValueError("step: the environment is closed")
        if not hasattr(self, "_ended"):
            raise ValueError("step: call reset first")
        obs, reward, terminated, truncated, info = self._vec.step(actions)
        now = time.perf_counter()
        restarted = self._ended
        self._return[restarted] = 0.0
        self._length[restarted] = 0
        self._t0[restarted] = now
        moved = ~restarted
        self._return[moved] += reward[moved]
        self._length[moved] += 1
        ended = terminated | truncated
        info["episode"] = {"r": np.where(ended, self._return, 0.0),
                           "l": np.where(ended, self._length, 0),
                           "t": np.where(ended, np.round(now - self._t0, 6), 0.0)}
        info["_episode"] = ended
        self._ended = ended
        return obs, reward, terminated, truncated, info

    def episode_info(self, episode):
        """The description of task-set episode ``episode`` (as
        ``info["episode_id"]`` names it): house, question or subgoal, ..."""
        return self.task_set.episode_info(int(episode))

    def close(self):
        """Releases the environments and their threads; reset and step then
        raise. Closing twice is allowed."""
        self._vec = None

    def __len__(self):
        return self.num_envs

    def __repr__(self):
        return f"<nmc VectorEnv {self.task_set.task} x {self.num_envs}>"


def make(task, dataset=None, **kwargs):
    """``make('eqa', 'out/small/data', split='val')``, ``make('find-room',
    dataset, spawns='suitable-room')``."""
    if task == "eqa":
        return EqaEnv(dataset, **kwargs)
    return SubgoalEnv(task, dataset, **kwargs)


def make_vec(task, dataset=None, num_envs=64, split="train", spawns="expert",
             outputs=DEFAULT_OUTPUTS, rewards=None, max_actions=0, image_size=0, num_threads=0,
             house=None, goals=None, spawn_poses=None, spawn_rooms=None, agent=None):
    """A VectorEnv of ``task`` (as :func:`make`)."""
    if task == "eqa":
        if house is not None:
            raise ValueError("house: EQA episodes come from a dataset's questions")
        ts = _core.TaskSet.from_dataset(_dataset(dataset), split, "eqa", spawns, image_size)
    else:
        ts = _subgoal_set(task, dataset, house, split, spawns, goals, spawn_poses, spawn_rooms,
                          agent, image_size)
    return VectorEnv(ts, num_envs, outputs, rewards, max_actions, num_threads)
