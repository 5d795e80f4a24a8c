"""Baselines of the imputation study (D4.3 Figure 23): Vanilla-MOT and PCF crowd synthesis.

Like ``impute_crowd``, each baseline returns the *virtual* agents only; the evaluated set of a
method is the tracked agents (robot + detections) plus what it returns.

- Vanilla-MOT predicts nothing where the robot does not see: no virtual agent.
- PCF synthesis (reference code ``pcf.py``/``pcf_crowd_synthesis.py``). Pair correlation
      g(r) = sum_{i != j} exp(-(d_ij - r)^2 / sigma^2) / (sqrt(pi) sigma) / A(r),
      A(r) = pi (r + 0.5)^2 - pi max(r - 0.5, 0)^2,   sigma = 0.25 m,
  at r = 0.2, 0.3, ..., 4.9 m (48 radii, as the reference code; over ordered pairs). Target
  g* = mean g over the training frames, then the element-wise max with g of the known points;
  N_max is drawn from the training frames' agent counts. A candidate is accepted if
  g_all(r) <= g*(r) + 0.04 at every r; at most 5000 tries; it stops once known + virtual
  points reach N_max. The tries run in one numba kernel on the caller's Generator; its numpy
  twin ``_synthesise_numpy`` is the readable version.

Options: ``region`` "blind" (default: candidates uniform over the blind cells, as ours fills)
or "bbox" (reference code: the whole grid box); ``double_count_detections=True`` reproduces the
reference evaluation's quirk of adding the detections twice. ``learn_pcf_prior`` bins the
training pair distances at 1 mm (error under 0.1 % of max g); ``pair_correlation`` is exact.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import Literal

import numba as nb
import numpy as np
from scipy.spatial.distance import pdist

from crowdkit.errors import InputError
from crowdkit.geometry import as_points
from crowdkit.grid import Grid

__all__ = ["PCF_RADII_M", "PCFPrior", "PCFParams", "annulus_area", "pair_correlation",
           "learn_pcf_prior", "impute_pcf", "impute_vanilla_mot"]

PCF_RADII_M = np.round(np.arange(0.2, 5.0, 0.1), 10)


def impute_vanilla_mot(*, agents_xy) -> np.ndarray:
    """Vanilla-MOT: the tracked set itself, so no virtual agent: an empty (0, 2) array."""
    as_points(agents_xy, "agents_xy")
    return np.empty((0, 2))


def annulus_area(radii_m: np.ndarray) -> np.ndarray:
    """A(r) = pi (r + 0.5)^2 - pi max(r - 0.5, 0)^2 in m^2."""
    r = np.asarray(radii_m, dtype=float)
    return np.pi * (r + 0.5) ** 2 - np.pi * np.maximum(r - 0.5, 0.0) ** 2


def _kernel_sum(d: np.ndarray, radii_m: np.ndarray, sigma_m: float,
                weights: np.ndarray | None = None) -> np.ndarray:
    """sum_d w_d exp(-(d - r)^2 / sigma^2) / (sqrt(pi) sigma) for every r."""
    k = np.exp(-((d[:, None] - radii_m[None, :]) ** 2) / sigma_m ** 2) / (np.sqrt(np.pi) * sigma_m)
    return k.sum(axis=0) if weights is None else weights @ k


def pair_correlation(*, points, radii_m: np.ndarray = PCF_RADII_M,
                     sigma_m: float = 0.25) -> np.ndarray:
    """g(r) of a point set (n, 2) at ``radii_m``; 0 for fewer than two points."""
    p = as_points(points, "points")
    r = np.asarray(radii_m, dtype=float)
    if len(p) < 2:
        return np.zeros(r.size)
    return 2.0 * _kernel_sum(pdist(p), r, sigma_m) / annulus_area(r)


@dataclass(frozen=True, eq=False)   # holds arrays: compare fields, not records
class PCFPrior:
    """Target g*(r) (mean over training frames) and the agent count of each training frame."""

    radii_m: np.ndarray
    target: np.ndarray
    counts: np.ndarray
    sigma_m: float = 0.25


def learn_pcf_prior(*, frames: Iterable, radii_m: np.ndarray = PCF_RADII_M,
                    sigma_m: float = 0.25, bin_m: float = 0.001) -> PCFPrior:
    """Mean g(r) over training frames, each an (n_f, 2) array of positions, and their counts."""
    r = np.asarray(radii_m, dtype=float)
    d_max = float(r.max()) + 6 * sigma_m    # farther pairs add < e^-36 to any g(r)
    edges = np.arange(0.0, d_max + bin_m, bin_m)
    hist = np.zeros(edges.size - 1)
    counts = []
    for f in frames:
        p = as_points(f, "frame")
        counts.append(len(p))
        if len(p) >= 2:
            hist += np.histogram(pdist(p), bins=edges)[0]
    if not counts:
        raise InputError("learn_pcf_prior needs at least one training frame")
    centres = 0.5 * (edges[:-1] + edges[1:])
    used = hist > 0
    g = 2.0 * _kernel_sum(centres[used], r, sigma_m, hist[used]) / annulus_area(r) / len(counts)
    return PCFPrior(radii_m=r, target=g, counts=np.asarray(counts, dtype=np.int64),
                    sigma_m=sigma_m)


@dataclass(frozen=True)
class PCFParams:
    """``region`` "blind" (default) or "bbox" (reference); tolerance 0.04; at most 5000 tries."""

    region: Literal["blind", "bbox"] = "blind"
    tolerance: float = 0.04
    max_tries: int = 5000
    double_count_detections: bool = False

    def __post_init__(self) -> None:
        bad = [k for k, ok in (("region", self.region in ("blind", "bbox")),
                               ("tolerance", self.tolerance >= 0),
                               ("max_tries", self.max_tries >= 0)) if not ok]
        if bad:
            raise InputError(f"invalid PCFParams {bad}: {self}", argument=bad[0])


def impute_pcf(*, grid: Grid, blind, known_xy, prior: PCFPrior, params: PCFParams = PCFParams(),
               seed: int = 0, _engine: str = "numba") -> np.ndarray:
    """Virtual agents (k, 2) synthesised so the crowd's g(r) stays under the learned target.

    ``known_xy`` (n, 2) the robot and the detected agents; ``blind`` (ny, nx) bool map.
    (``_engine="numpy"`` runs the plain-numpy twin of the kernel, for tests.)
    """
    b = np.asarray(blind)
    if b.shape != grid.shape or b.dtype != bool:
        raise InputError(f"blind must be a boolean map of shape {grid.shape}, got {b.shape} "
                         f"{b.dtype}")
    known = as_points(known_xy, "known_xy")
    rng = np.random.default_rng(seed)
    r, sigma = prior.radii_m, prior.sigma_m
    g = pair_correlation(points=known, radii_m=r, sigma_m=sigma)
    bound = np.maximum(prior.target, g) + params.tolerance
    n_max = int(rng.choice(prior.counts)) if prior.counts.size else 0
    iy, ix = np.nonzero(b)
    if params.region == "blind" and iy.size == 0:
        n_max = 0
    pts = np.empty((len(known) + max(n_max - len(known), 0), 2))
    pts[:len(known)] = known
    synthesise = _synthesise_numpy if _engine == "numpy" else _synthesise
    n = synthesise(rng, g, bound, np.asarray(r, float), annulus_area(r), float(sigma), pts,
                   len(known), n_max, int(params.max_tries), params.region == "blind",
                   iy.astype(np.int64), ix.astype(np.int64), float(grid.x_min_m),
                   float(grid.y_min_m), float(grid.cell_m), int(grid.nx), int(grid.ny))
    virtual = pts[len(known):n].copy()
    return np.vstack([known, virtual]) if params.double_count_detections else virtual


def _candidate(rng, blind_region, iy, ix, x_min, y_min, cell_m, nx, ny):
    """One uniform candidate: in a uniform blind cell, or in the whole grid box."""
    if blind_region:
        c = rng.integers(0, iy.size)
        x = x_min + (ix[c] + rng.random()) * cell_m
        y = y_min + (iy[c] + rng.random()) * cell_m
    else:
        x = x_min + rng.random() * nx * cell_m
        y = y_min + rng.random() * ny * cell_m
    return x, y


def _synthesise_numpy(rng, g, bound, radii, area, sigma, pts, n, n_max, max_tries, blind_region,
                      iy, ix, x_min, y_min, cell_m, nx, ny) -> int:
    """The tries of impute_pcf in numpy: candidates written into pts[n:], returns the new n."""
    for _ in range(max_tries):
        if n >= n_max:
            break
        x, y = _candidate(rng, blind_region, iy, ix, x_min, y_min, cell_m, nx, ny)
        d = np.hypot(pts[:n, 0] - x, pts[:n, 1] - y)
        g_new = g + 2.0 * _kernel_sum(d, radii, sigma) / area   # only the new point's pairs
        if np.all(g_new <= bound):
            g = g_new
            pts[n] = x, y
            n += 1
    return n


_candidate_nb = nb.njit(cache=True)(_candidate)


# exp(-x) is exactly 0.0 in IEEE double for x > 745.2: a pair farther than that from a radius
# adds exactly nothing to g there, so skipping it changes no sum
_EXP_ZERO = 746.0


@nb.njit(cache=True, nogil=True)
def _synthesise(rng, g, bound, radii, area, sigma, pts, n, n_max, max_tries, blind_region,
                iy, ix, x_min, y_min, cell_m, nx, ny) -> int:
    """``_synthesise_numpy`` compiled, with the same draws, sums and tests: per radius, the
    candidate's kernel sum over the points in their order (numpy's axis-0 sum), and the
    try rejected at the first radius whose bound it breaks."""
    g = g.copy()
    k = np.empty(radii.size)
    d = np.empty(pts.shape[0])
    norm = np.sqrt(np.pi) * sigma
    s2 = sigma ** 2
    reach = sigma * np.sqrt(_EXP_ZERO)
    for _ in range(max_tries):
        if n >= n_max:
            break
        x, y = _candidate_nb(rng, blind_region, iy, ix, x_min, y_min, cell_m, nx, ny)
        for a in range(n):
            d[a] = np.hypot(pts[a, 0] - x, pts[a, 1] - y)
        ok = True
        for j in range(radii.size):
            kj = 0.0
            for a in range(n):
                u = d[a] - radii[j]
                if abs(u) < reach:
                    kj += np.exp(-(u ** 2) / s2) / norm
            k[j] = kj
            if not g[j] + 2.0 * kj / area[j] <= bound[j]:
                ok = False
                break
        if ok:
            for j in range(radii.size):
                g[j] = g[j] + 2.0 * k[j] / area[j]
            pts[n, 0], pts[n, 1] = x, y
            n += 1
    return n
