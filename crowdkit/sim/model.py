"""Small records describing a scenario: the world, agents, obstacles (UMANS names and defaults)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from crowdkit.errors import InputError
from crowdkit.sim.policy import SYMMETRY_BREAKING_MPS, Policy

MAX_STEPS = 100_000  # default cap on a run's steps (10,000 s at Δt = 0.1 s): see capped_steps


@dataclass(frozen=True)
class World:
    """``Infinite`` plane, or ``Toric`` rectangle [−w/2, w/2] × [−h/2, h/2] that wraps around."""

    kind: str = "infinite"
    width_m: float | None = None
    height_m: float | None = None

    def __post_init__(self):
        if self.kind not in ("infinite", "toric"):
            raise InputError(f"world kind must be 'infinite' or 'toric', got {self.kind!r}")
        if self.kind == "toric" and not (self.width_m and self.height_m and self.width_m > 0
                                         and self.height_m > 0):
            raise InputError("a toric world needs positive width_m and height_m")

    @property
    def is_toric(self) -> bool:
        return self.kind == "toric"


@dataclass(frozen=True)
class AgentSpec:
    """One ``<Agent>``: disk of radius ``radius_m`` walking to one static goal."""

    position: tuple[float, float]
    goal: tuple[float, float] | None = None  # None: stays where it is (UMANS: goal = position)
    policy_id: int = 0
    id: int | None = None
    radius_m: float = 0.24  # rad
    pref_speed: float = 1.4  # pref_speed, m/s
    max_speed: float = 1.8  # max_speed, m/s
    max_acceleration: float = 5.0  # max_acceleration, m/s²
    remove_at_goal: bool = False
    start_time_s: float = 0.0

    def __post_init__(self):
        for name in ("radius_m", "pref_speed", "max_speed", "max_acceleration"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v >= 0) or (name == "radius_m" and v == 0):
                raise InputError(f"{name} must be a finite number "
                                 f"{'>' if name == 'radius_m' else '≥'} 0, got {v!r}",
                                 argument=name)
        for name in ("position", "goal"):
            v = getattr(self, name)
            if v is not None and not (np.isfinite(v).all() and np.abs(v).max() <= 1e6):
                raise InputError(f"{name} must be finite and within ±1e6 m, got {v!r}",
                                 argument=name)


@dataclass(frozen=True)
class Scenario:
    """A whole simulation: Δt, end time, world, policies by id, agents, obstacle polygons.

    ``umans_bugs``: the engine reproduces UMANS's arithmetic too (see ``simulation``); the cost
    functions carry their own flag, set by the same loader option. ``symmetry_breaking_mps``: ε of
    the symmetry-breaking draw (see ``policy``); None: ``SYMMETRY_BREAKING_MPS``, or 0 with
    ``umans_bugs``."""

    name: str
    dt_s: float
    end_time_s: float | None
    world: World
    policies: dict[int, Policy]
    agents: tuple[AgentSpec, ...]
    obstacles: tuple[np.ndarray, ...] = field(default=())  # each (k, 2) polygon vertices
    source: str | None = None
    umans_bugs: bool = False
    symmetry_breaking_mps: float | None = None
    files: tuple[str, ...] = ()  # the files it was read from: the scenario, then its includes

    def __post_init__(self):
        e = self.symmetry_breaking_mps
        if e is not None and not (np.isfinite(e) and e >= 0):
            raise InputError(f"symmetry_breaking_mps must be a finite number ≥ 0, got {e}")

    @property
    def symmetry_breaking_eps(self) -> float:
        """The ε (m/s) in effect."""
        if self.symmetry_breaking_mps is not None:
            return float(self.symmetry_breaking_mps)
        return 0.0 if self.umans_bugs else SYMMETRY_BREAKING_MPS

    def n_steps(self) -> int:
        """UMANS runs ceil(end_time / Δt) steps."""
        if self.end_time_s is None:
            raise InputError(f"scenario '{self.name}' has no end_time; pass n_steps")
        return int(np.ceil(self.end_time_s / self.dt_s - 1e-9))

    def capped_steps(self, max_steps: int | None = None) -> tuple[int, bool]:
        """(steps to run, whether the cap cut them): :meth:`n_steps`, at most ``max_steps``
        (None: ``MAX_STEPS``); a scenario without end_time runs ``max_steps`` when given."""
        cap = MAX_STEPS if max_steps is None else int(max_steps)
        if cap < 0:
            raise InputError(f"max_steps must be ≥ 0, got {max_steps!r}", argument="max_steps")
        if self.end_time_s is None:
            if max_steps is None:
                raise InputError(f"scenario '{self.name}' has no end_time; pass max_steps")
            return cap, False
        want = float(np.ceil(self.end_time_s / self.dt_s - 1e-9))  # may exceed any int
        return (int(want), False) if want <= cap else (cap, True)

