"""Occupancy likelihood q(x) of an unseen agent (D4.3 section 2.2.5.3, Algorithm 1 lines 5-17).

    q(x) = B(x) * prod_i F_i(x),
    F_i(x) = p(delta | tau = S, H)  if territory(x) == community(i)   (strong-tie pdf)
           = p(delta | tau = A, H)  otherwise                          (absent-tie pdf)
    delta  = R_i^T (x - x_i),   R_i the rotation by agent i's heading theta_i = atan2(v_i),

over the robot, the detected agents and the agents imputed so far. B(x) is the blind-spot map
(True = no LiDAR ray passed through the cell), the visibility term p(v(x) = 0) of D4.3 as the
reference code uses it: a hard 0/1 factor, and the community term is the hard territory label.

Histograms are any object with ``lookup(kind, dx, dy) -> array`` (kind "strong" or "absent",
displacement in metres in agent i's frame, x along its heading), padded with 1 beyond its range
(``crowdkit.ties.histogram.TieHistograms`` is one). Since F_i = 1 beyond the histogram's range
r_max (5 m, read from ``rho_edges`` when the object has it), each agent is evaluated only on the
blind cells inside its disk of radius r_max: a slice of the grid, never the whole map per agent.

Choices:
- An agent with zero (or NaN) velocity has heading theta = 0 (the grid's +x axis), as atan2 gives.
- The reference code's extra transforms of the pdf at run time (fourth root, clip to 1.05, fade to
  1 beyond 2.5 m) belong to how the histograms are built, not here: ``lookup`` is used as is.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from crowdkit.errors import InputError
from crowdkit.grid import Grid

__all__ = ["TieLookup", "StyledLookup", "compute_likelihood", "update_likelihood",
           "histogram_range_m"]

DEFAULT_RANGE_M = 5.0  # D4.3: polar histograms on [0, 5 m], constant padding 1 beyond


class TieLookup(Protocol):
    """The part of the tie histograms q(x) needs."""

    def lookup(self, kind: str, dx: np.ndarray, dy: np.ndarray) -> np.ndarray: ...


@dataclass(frozen=True)
class StyledLookup:
    """Histograms whose ``lookup`` takes extra keywords, bound to them: e.g.
    ``StyledLookup(tie_histograms, {"style": "reference"})`` for the reference code's pdf."""

    histograms: object
    options: dict

    @property
    def rho_edges(self):
        return getattr(self.histograms, "rho_edges", None)

    def lookup(self, kind: str, dx: np.ndarray, dy: np.ndarray) -> np.ndarray:
        return self.histograms.lookup(kind, dx, dy, **self.options)


def histogram_range_m(histograms: TieLookup, window_m: float | None = None) -> float:
    """Radius beyond which F_i = 1: ``window_m`` if given, else max(rho_edges), else 5 m."""
    if window_m is not None:
        if not window_m > 0:
            raise InputError(f"window_m must be > 0, got {window_m}")
        return float(window_m)
    edges = getattr(histograms, "rho_edges", None)
    return float(np.max(edges)) if edges is not None and np.size(edges) else DEFAULT_RANGE_M


def _check_histograms(histograms) -> None:
    if not callable(getattr(histograms, "lookup", None)):
        raise InputError("histograms must have a lookup(kind, dx, dy) method "
                         f"(e.g. crowdkit.ties.histogram.TieHistograms), got {type(histograms)}")


def tie_factor(histograms: TieLookup, dx: np.ndarray, dy: np.ndarray, heading: float,
               same: np.ndarray) -> np.ndarray:
    """F_i at world displacements (dx, dy) = x - x_i: strong pdf where ``same``, absent
    elsewhere."""
    c, s = np.cos(heading), np.sin(heading)
    du = c * dx + s * dy          # delta = R_i^T (x - x_i): along the heading
    dv = -s * dx + c * dy         # ... and to its left
    f = np.empty(dx.shape)
    if same.any():
        f[same] = histograms.lookup("strong", du[same], dv[same])
    if not same.all():
        f[~same] = histograms.lookup("absent", du[~same], dv[~same])
    if f.size and not (np.isfinite(f).all() and f.min() >= 0):
        raise InputError("histograms.lookup returned negative or non-finite values; "
                         "a tie pdf must be finite and >= 0")
    return f


def _heading(v: np.ndarray) -> float:
    return float(np.arctan2(v[1], v[0])) if np.isfinite(v).all() else 0.0


def _window(grid: Grid, xy: np.ndarray, radius_m: float) -> tuple[slice, slice]:
    """Rows/columns of the grid whose cells may lie within radius_m of xy (clipped)."""
    r = radius_m * grid.cells_per_m
    cx = (xy[0] - grid.x_min_m) * grid.cells_per_m
    cy = (xy[1] - grid.y_min_m) * grid.cells_per_m
    ix0, ix1 = max(int(np.floor(cx - r)), 0), min(int(np.ceil(cx + r)) + 1, grid.nx)
    iy0, iy1 = max(int(np.floor(cy - r)), 0), min(int(np.ceil(cy + r)) + 1, grid.ny)
    return slice(iy0, max(iy0, iy1)), slice(ix0, max(ix0, ix1))


def _check_maps(grid: Grid, **maps) -> None:
    for name, m in maps.items():
        if np.shape(m) != grid.shape:
            raise InputError(f"{name} must have the grid's shape {grid.shape}, got {np.shape(m)}")


def update_likelihood(*, q: np.ndarray, grid: Grid, territory_labels: np.ndarray, agent_xy,
                      agent_v, agent_community: int, histograms: TieLookup,
                      window_m: float | None = None) -> np.ndarray:
    """q(x) * F_new(x) for one new agent (Algorithm 1 line 24), as a new (ny, nx) array.

    Only the cells within the histogram range of the agent with q > 0 are evaluated.
    """
    _check_histograms(histograms)
    _check_maps(grid, q=q, territory_labels=territory_labels)
    xy = np.asarray(agent_xy, dtype=float).reshape(2)
    v = np.asarray(agent_v, dtype=float).reshape(2)
    if not np.isfinite(xy).all():
        raise InputError(f"agent_xy must be finite, got {xy}")
    radius = histogram_range_m(histograms, window_m)
    out = np.array(q, dtype=float, copy=True)
    rows, cols = _window(grid, xy, radius)
    sub = out[rows, cols]
    if sub.size == 0:
        return out
    X, Y = grid.centers()
    dx, dy = X[rows, cols] - xy[0], Y[rows, cols] - xy[1]
    live = (sub > 0) & (dx * dx + dy * dy <= radius * radius)
    same = territory_labels[rows, cols][live] == agent_community
    sub[live] *= tie_factor(histograms, dx[live], dy[live], _heading(v), same)
    return out


def compute_likelihood(*, grid: Grid, blind: np.ndarray, territory_labels: np.ndarray, agents_xy,
                       agents_v, community, histograms: TieLookup,
                       window_m: float | None = None) -> np.ndarray:
    """q(x) = B(x) prod_i F_i(x) on the grid (Algorithm 1 lines 5-17), shape (ny, nx).

    ``blind`` (ny, nx) bool, True = blind; ``territory_labels`` (ny, nx) community per cell;
    ``agents_xy``/``agents_v`` (n, 2) the robot and agents; ``community`` (n,) their labels.
    """
    from crowdkit.imputation.territory import as_agent_arrays

    _check_histograms(histograms)
    b = np.asarray(blind)
    _check_maps(grid, blind=b, territory_labels=territory_labels)
    if b.dtype != bool:
        raise InputError(f"blind must be a boolean map (True = blind), got dtype {b.dtype}")
    p, v = as_agent_arrays(agents_xy, agents_v, "agents")
    c = np.asarray(community)
    if c.shape != (len(p),):
        raise InputError(f"community must have shape ({len(p)},), got {c.shape}")
    q = b.astype(float)
    for i in range(len(p)):
        q = update_likelihood(q=q, grid=grid, territory_labels=territory_labels, agent_xy=p[i],
                              agent_v=v[i], agent_community=int(c[i]), histograms=histograms,
                              window_m=window_m)
    return q
