"""NMC from Python: the simulator, renderer, EQA dataset, expert, task
environments with Gymnasium's conventions, and (``nmc.agents``) the trained
agents.

Five lines to make a house, step an agent in it and look at the frames::

    import nmc
    house = nmc.House.generate(seed=7)
    sim = nmc.Simulator(house)
    obs, info = sim.reset(sim.world.random_free_pose(seed=0))
    obs, info = sim.step(nmc.FORWARD)
    obs["rgb"].shape, obs["depth"].dtype   # (64, 64, 3), float32
    nmc.save_png("frame.png", obs["rgb"])

``semantic_classes()[obs["semantic"][y, x]]`` names a pixel's class.

C++ errors arrive as ``ValueError`` (bad input, with the C++ message naming
the file, field or argument) or ``RuntimeError`` (a broken invariant).
"""

from nmc._core import (  # noqa: F401
    FORWARD,
    NUM_ACTIONS,
    NUM_SUBGOALS,
    STOP,
    TURN_LEFT,
    TURN_RIGHT,
    Dataset,
    House,
    Pose,
    Simulator,
    Vocabulary,
    World,
    action_name,
    object_types,
    png_bytes,
    room_types,
    save_png,
    shortest_path,
    subgoal_name,
)
from nmc import spaces  # noqa: F401


def semantic_classes():
    """The names of the ``semantic`` frame's classes, by id: 0 nothing
    (sky), 1 wall, 2 floor, 3 ceiling, then one per object type (4 +
    its index in ``object_types()``)."""
    return ["nothing", "wall", "floor", "ceiling"] + list(object_types())


from nmc.envs import EqaEnv, SubgoalEnv, VectorEnv, make, make_vec  # noqa: F401

__all__ = [
    "FORWARD", "TURN_LEFT", "TURN_RIGHT", "STOP", "NUM_ACTIONS",
    "Pose", "House", "World", "Simulator", "Dataset", "Vocabulary",
    "NUM_SUBGOALS", "action_name", "object_types", "room_types", "shortest_path", "subgoal_name",
    "save_png", "png_bytes", "semantic_classes",
    "spaces", "EqaEnv", "SubgoalEnv", "VectorEnv", "make", "make_vec",
]
