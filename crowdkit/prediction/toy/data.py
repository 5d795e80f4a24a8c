"""The multi-modal toy set of D4.3 section 2.1.4.4 (Figure 9), from the reference ``create_toy.py``.

C conditions start on a circle at theta_c = start + c * 360/C deg and walk radially inwards; after
the n_obs observed points each splits into M modes turning by (m - (M-1)/2) * turn_deg; predicted
point k lies at radius r_k and angle theta_c + turn_m + sum_{j<=k} e_j, e_j ~ U(-w_j, w_j) (or
N(0, w_j^2)) deg, so the noise accumulates along a track. Coordinates are normalised units (called
metres); ``dt_s`` = 1. Defaults, the reference's earlier variant and the sample order:
docs/prediction.md.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from crowdkit.errors import InputError
from crowdkit.prediction.windows import WindowSet, windows_from_arrays

NOISE_KINDS = ("uniform", "normal")

@dataclass(frozen=True)
class ToyParams:
    """Geometry and noise of the toy set (reference ``create_toy.py`` defaults; angles in deg).

    ``radii`` are the n_obs observed then the predicted points' distances to the centre;
    ``noise_deg`` the half-width (uniform) or sigma (normal) of the angular noise added at each
    predicted point (one per predicted point, accumulated along the track).
    """

    n_conditions: int = 6
    n_modes: int = 3
    n_per_mode: int = 12
    n_obs: int = 2
    radii: tuple[float, ...] = (1.0, 0.75, 0.5, 0.25)
    turn_deg: float = 16.0
    noise: str = "uniform"
    noise_deg: tuple[float, ...] = (2.0, 3.0)
    start_angle_deg: float = 0.0
    dt_s: float = 1.0
    seed: int = 30

    def __post_init__(self) -> None:
        object.__setattr__(self, "radii", tuple(float(r) for r in self.radii))
        object.__setattr__(self, "noise_deg", tuple(float(w) for w in self.noise_deg))
        checks = {
            "n_conditions": self.n_conditions >= 1, "n_modes": self.n_modes >= 1,
            "n_per_mode": self.n_per_mode >= 1, "n_obs": 2 <= self.n_obs < len(self.radii),
            "radii": all(r >= 0 for r in self.radii), "noise": self.noise in NOISE_KINDS,
            "noise_deg": len(self.noise_deg) == len(self.radii) - self.n_obs
            and all(w >= 0 for w in self.noise_deg),
            "dt_s": self.dt_s > 0,
        }
        for key, ok in checks.items():
            if not ok:
                raise InputError(f"invalid value {getattr(self, key)!r}", argument=key)

    @property
    def n_pred(self) -> int:
        return len(self.radii) - self.n_obs

    @property
    def n_samples(self) -> int:
        return self.n_conditions * self.n_modes * self.n_per_mode


@dataclass(frozen=True, eq=False)
class ToySet:
    """Toy samples: obs (N, n_obs, 2), fut (N, n_pred, 2), condition, mode and frame (N,)."""

    obs: np.ndarray
    fut: np.ndarray
    condition: np.ndarray
    mode: np.ndarray
    frame: np.ndarray
    params: ToyParams

    def __len__(self) -> int:
        return int(self.obs.shape[0])

    def windows(self) -> WindowSet:
        """All samples as a WindowSet, each agent alone (the toy has no interactions)."""
        return windows_from_arrays(self.obs, self.fut, dt_s=self.params.dt_s, scene="toy")

    def condition_obs(self) -> np.ndarray:
        """(C, n_obs, 2): the observation x_{-tau:0} of each condition."""
        first = np.array([np.flatnonzero(self.condition == c)[0]
                          for c in range(self.params.n_conditions)])
        return self.obs[first]

    def real_set(self, *, n_per_condition: int = 20) -> tuple[np.ndarray, np.ndarray]:
        """S_r: the first ``n_per_condition`` futures of each
        condition (frame order), and labels."""
        per = self.params.n_modes * self.params.n_per_mode
        if not 1 <= n_per_condition <= per:
            raise InputError(f"n_per_condition={n_per_condition} must be in [1, {per}] "
                             f"(samples per condition of this toy set)")
        keep = self.frame < n_per_condition
        return self.fut[keep], self.condition[keep]

    def to_arrays(self) -> dict[str, np.ndarray]:
        return {"obs": self.obs, "fut": self.fut, "condition": self.condition, "mode": self.mode,
                "frame": self.frame}


def _polar(r: np.ndarray, angle_rad: np.ndarray) -> np.ndarray:
    return np.stack([r * np.cos(angle_rad), r * np.sin(angle_rad)], axis=-1)


def generate_toy(*, params: ToyParams = ToyParams()) -> ToySet:
    """The Figure 9 toy set of ``params``, reproducible by ``params.seed`` (see module
    docstring)."""
    p = params
    ii = np.arange(p.n_samples)
    per = p.n_modes * p.n_per_mode
    condition = ii // per
    mode = ii % p.n_modes
    frame = ii % per
    base = np.deg2rad(p.start_angle_deg + condition * 360.0 / p.n_conditions)  # (N,)
    radii = np.asarray(p.radii)
    obs = _polar(radii[None, : p.n_obs], np.broadcast_to(base[:, None], (p.n_samples, p.n_obs)))
    rng = np.random.default_rng(p.seed)
    w = np.asarray(p.noise_deg)
    if p.noise == "uniform":
        e = rng.uniform(-1.0, 1.0, size=(p.n_samples, p.n_pred)) * w
    else:
        e = rng.normal(0.0, 1.0, size=(p.n_samples, p.n_pred)) * w
    turn = (mode - (p.n_modes - 1) / 2.0) * p.turn_deg  # (-16, 0, 16) deg for M = 3
    ang = base[:, None] + np.deg2rad(turn[:, None] + np.cumsum(e, axis=1))
    fut = _polar(radii[None, p.n_obs:], ang)
    return ToySet(obs=obs, fut=fut, condition=condition.astype(np.int64),
                  mode=mode.astype(np.int64), frame=frame.astype(np.int64), params=p)


def toy_params_from_dict(d: Mapping) -> ToyParams:
    """ToyParams from a plain mapping (config), refusing unknown keys."""
    known = set(ToyParams.__dataclass_fields__)
    unknown = set(d) - known
    if unknown:
        raise InputError(f"unknown keys {sorted(unknown)}; known: {sorted(known)}",
                         argument=sorted(unknown)[0])
    return ToyParams(**dict(d))
