"""Action and observation spaces described as plain objects, with the
attributes and methods of Gymnasium's (``shape``, ``dtype``, ``n``,
``sample()``, ``contains()``, ``seed()``), since Gymnasium itself is not
packaged for Debian. ``nmc.spaces.to_gymnasium`` converts them where
Gymnasium is installed."""

import numpy as np


class Space:
    def __init__(self, shape, dtype, seed=None):
        self.shape = None if shape is None else tuple(shape)
        self.dtype = None if dtype is None else np.dtype(dtype)
        self._rng = np.random.default_rng(seed)

    def seed(self, seed=None):
        self._rng = np.random.default_rng(seed)
        return [seed]

    def __contains__(self, x):
        return self.contains(x)


class Discrete(Space):
    """Integers 0 .. n - 1."""

    def __init__(self, n, seed=None):
        super().__init__((), np.int64, seed)
        self.n = int(n)

    def sample(self):
        return int(self._rng.integers(self.n))

    def contains(self, x):
        # What step() accepts: Python or NumPy integers, not bools or floats.
        if isinstance(x, (bool, np.bool_)) or not isinstance(x, (int, np.integer)):
            return False
        return 0 <= int(x) < self.n

    def __repr__(self):
        return f"Discrete({self.n})"


class MultiDiscrete(Space):
    """A vector of integers, element i in 0 .. nvec[i] - 1 (a batch of
    Discrete actions)."""

    def __init__(self, nvec, seed=None):
        self.nvec = np.asarray(nvec, dtype=np.int64)
        super().__init__(self.nvec.shape, np.int64, seed)

    def sample(self):
        return self._rng.integers(self.nvec).astype(np.int64)

    def contains(self, x):
        x = np.asarray(x)
        return (x.shape == self.shape and np.issubdtype(x.dtype, np.integer)
                and bool(np.all((x >= 0) & (x < self.nvec))))

    def __repr__(self):
        return f"MultiDiscrete({self.nvec.tolist()})"


class Box(Space):
    """Arrays of `shape` and `dtype` with elements in [low, high]."""

    def __init__(self, low, high, shape, dtype, seed=None):
        super().__init__(shape, dtype, seed)
        self.low = np.full(self.shape, low, dtype=self.dtype)
        self.high = np.full(self.shape, high, dtype=self.dtype)

    def sample(self):
        if np.issubdtype(self.dtype, np.integer):
            return self._rng.integers(self.low, self.high, endpoint=True).astype(self.dtype)
        # As Gymnasium: uniform where bounded, low + exponential where only
        # the lower bound is finite (depth's Box(0, inf)), normal if neither.
        lo, hi = self.low.astype(np.float64), self.high.astype(np.float64)
        out = self._rng.normal(size=self.shape)
        both = np.isfinite(lo) & np.isfinite(hi)
        below = np.isfinite(lo) & ~np.isfinite(hi)
        above = ~np.isfinite(lo) & np.isfinite(hi)
        out[both] = self._rng.uniform(lo[both], hi[both])
        out[below] = lo[below] + self._rng.exponential(size=int(below.sum()))
        out[above] = hi[above] - self._rng.exponential(size=int(above.sum()))
        return out.astype(self.dtype)

    def contains(self, x):
        x = np.asarray(x)
        return (x.shape == self.shape and np.can_cast(x.dtype, self.dtype)
                and bool(np.all((x >= self.low) & (x <= self.high))))

    def __repr__(self):
        return f"Box({self.low.min()}, {self.high.max()}, {self.shape}, {self.dtype})"


class Dict(Space):
    """A dict of named spaces (an observation of several arrays)."""

    def __init__(self, spaces, seed=None):
        super().__init__(None, None, seed)
        self.spaces = dict(spaces)

    def seed(self, seed=None):
        seeds = np.random.SeedSequence(seed).spawn(len(self.spaces))
        for s, ss in zip(self.spaces.values(), seeds):
            s.seed(int(ss.generate_state(1)[0]))
        return [seed]

    def sample(self):
        return {k: s.sample() for k, s in self.spaces.items()}

    def contains(self, x):
        return (isinstance(x, dict) and x.keys() == self.spaces.keys()
                and all(s.contains(x[k]) for k, s in self.spaces.items()))

    def __getitem__(self, key):
        return self.spaces[key]

    def keys(self):
        return self.spaces.keys()

    def __repr__(self):
        return "Dict(" + ", ".join(f"{k}: {s!r}" for k, s in self.spaces.items()) + ")"


def to_gymnasium(space):
    """The same space as a gymnasium.spaces object (needs gymnasium)."""
    try:
        import gymnasium  # noqa: PLC0415 - optional dependency
    except ImportError as e:
        raise ImportError("nmc.spaces.to_gymnasium needs the gymnasium package (pip install "
                          "gymnasium); nmc's environments and spaces work without it") from e

    g = gymnasium.spaces
    if isinstance(space, Discrete):
        return g.Discrete(space.n)
    if isinstance(space, MultiDiscrete):
        return g.MultiDiscrete(space.nvec)
    if isinstance(space, Box):
        return g.Box(space.low, space.high, space.shape, space.dtype)
    if isinstance(space, Dict):
        return g.Dict({k: to_gymnasium(s) for k, s in space.spaces.items()})
    raise TypeError(f"not an nmc space: {space!r}")
