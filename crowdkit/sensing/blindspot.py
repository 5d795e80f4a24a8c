"""Blind-spot map B of one scan on a :class:`crowdkit.grid.Grid` (D4.3 §2.2, imputation input).

A cell is *visible* iff some ray's open segment [origin, hit point) passes through it (a
segment of positive length inside the cell); every other cell is *blind*: behind a hit,
beyond range, or between rays. The returned array is boolean (ny, nx), ``True`` = blind.

The reference samples each ray at 1 % steps of 8 m (8 cm) and clears the cells of the samples,
which misses cells a ray only clips. We walk each ray through the grid exactly
(Amanatides & Woo 1987, "A fast voxel traversal algorithm"): the cells a segment crosses are
visited in order by stepping across whichever cell boundary (x or y) comes first; a step
through a cell corner moves diagonally (the two side cells are only touched in a point).
Segments start at the sensor origin (the robot's own footprint and the dead zone below
``range_min`` count as seen) and end at the hit point, or at ``range_max`` on a miss. Rays are
clipped to the grid, so the origin may lie outside it (scene-wide grids).
"""

from __future__ import annotations

import numba as nb
import numpy as np
import pandas as pd

from crowdkit.errors import InputError
from crowdkit.grid import Grid
from crowdkit.sensing.lidar import Scan


@nb.njit(cache=True)
def _axis_step(i, g0, d):
    """Amanatides-Woo along one axis from cell i: (step, t of the first boundary, t per cell)."""
    if d > 0.0:
        return 1, (i + 1 - g0) / d, 1.0 / d
    if d < 0.0:
        return -1, (i - g0) / d, -1.0 / d
    return 0, np.inf, np.inf


@nb.njit(cache=True, nogil=True)
def _mark_seen(gx0, gy0, ux, uy, t_end, nx, ny, seen):
    """Set seen[iy, ix] for every cell crossed by the segments gx0 + t u, 0 <= t < t_end[k].

    Coordinates are in cell units (x - x_min) * cells_per_m; ``u`` are unit directions.
    """
    for k in range(ux.shape[0]):
        dx = ux[k]
        dy = uy[k]
        # slab clipping of the ray to the grid box [0, nx] x [0, ny]
        t_lo = 0.0
        t_hi = t_end[k]
        if dx != 0.0:
            ta = (0.0 - gx0) / dx
            tb = (nx - gx0) / dx
            if ta > tb:
                ta, tb = tb, ta
            t_lo = max(t_lo, ta)
            t_hi = min(t_hi, tb)
        elif gx0 < 0.0 or gx0 > nx:
            continue
        if dy != 0.0:
            ta = (0.0 - gy0) / dy
            tb = (ny - gy0) / dy
            if ta > tb:
                ta, tb = tb, ta
            t_lo = max(t_lo, ta)
            t_hi = min(t_hi, tb)
        elif gy0 < 0.0 or gy0 > ny:
            continue
        if t_hi <= t_lo:
            continue
        # the cell of the point just after t_lo: on a boundary, the side the ray goes to
        px = gx0 + t_lo * dx
        py = gy0 + t_lo * dy
        ix = int(np.floor(px)) if dx >= 0.0 else int(np.ceil(px)) - 1
        iy = int(np.floor(py)) if dy >= 0.0 else int(np.ceil(py)) - 1
        ix = min(max(ix, 0), nx - 1)
        iy = min(max(iy, 0), ny - 1)
        sx, tx, ddx = _axis_step(ix, gx0, dx)
        sy, ty, ddy = _axis_step(iy, gy0, dy)
        while True:
            seen[iy, ix] = True
            if tx < ty:
                if tx >= t_hi:
                    break
                ix += sx
                tx += ddx
            elif ty < tx:
                if ty >= t_hi:
                    break
                iy += sy
                ty += ddy
            else:  # through a corner: diagonal step
                if tx >= t_hi:
                    break
                ix += sx
                iy += sy
                tx += ddx
                ty += ddy
            if ix < 0 or ix >= nx or iy < 0 or iy >= ny:
                break


def blind_spot_grid(*, scan: Scan, grid: Grid) -> np.ndarray:
    """Boolean (ny, nx) map, True where no ray of ``scan`` passed
    through the cell before its hit."""
    if not isinstance(grid, Grid):
        raise InputError(f"grid must be a crowdkit.grid.Grid, got {type(grid).__name__}")
    if not isinstance(scan, Scan):
        raise InputError(f"scan must be a crowdkit.sensing.Scan, got {type(scan).__name__}")
    cpm = grid.cells_per_m
    seen = np.zeros(grid.shape, dtype=np.bool_)
    _mark_seen(float((scan.origin[0] - grid.x_min_m) * cpm),
               float((scan.origin[1] - grid.y_min_m) * cpm),
               np.cos(scan.angles), np.sin(scan.angles),
               np.ascontiguousarray(scan.ranges * cpm, dtype=float),
               int(grid.nx), int(grid.ny), seen)
    return ~seen


def window_grid(*, origin, half_size_m: float = 8.0, cells_per_m: float = 8.0,
                aligned: bool = True, clip_to: Grid | None = None) -> Grid:
    """A square window [origin ± half_size_m] around the robot.

    With ``aligned`` the window snaps outwards to the global lattice of spacing 1/cells_per_m
    (cell edges at integer multiples), so windows of successive frames share cells. With
    ``clip_to`` (e.g. the :func:`scene_grid` of the recording) the window is first cut to that
    grid's box; it keeps at least one cell when the robot stands outside the box.
    """
    o = np.asarray(origin, dtype=float)
    if o.shape != (2,) or not np.isfinite(o).all():
        raise InputError(f"origin must be a finite (x, y) pair, got {origin!r}", argument="origin")
    if not (np.isfinite(half_size_m) and half_size_m > 0):
        raise InputError(f"half_size_m must be > 0, got {half_size_m!r}", argument="half_size_m")
    lo = o - half_size_m
    hi = o + half_size_m
    if clip_to is not None:
        box = clip_to.extent
        lo = np.maximum(lo, (box[0], box[2]))
        hi = np.minimum(hi, (box[1], box[3]))
    if aligned:  # (a clipped edge already on the lattice stays there despite rounding)
        lo = np.floor(lo * cells_per_m + 1e-9) / cells_per_m
        hi = np.ceil(hi * cells_per_m - 1e-9) / cells_per_m
    hi = np.maximum(hi, lo + 1.0 / cells_per_m)
    return Grid.around(x_min_m=lo[0], y_min_m=lo[1], x_max_m=hi[0], y_max_m=hi[1],
                       cells_per_m=cells_per_m)


def scene_grid(*, points, margin_m: float = 1.0, cells_per_m: float = 8.0,
               aligned: bool = True) -> Grid:
    """The bounding box of ``points`` ((n, 2) array, or a table with x/y columns) plus a margin."""
    if isinstance(points, pd.DataFrame):
        if not {"x", "y"} <= set(points.columns):
            raise InputError("points table needs 'x' and 'y' columns")
        p = points[["x", "y"]].to_numpy(dtype=float)
    else:
        p = np.asarray(points, dtype=float).reshape(-1, 2)
    if p.shape[0] == 0 or not np.isfinite(p).all():
        raise InputError("scene_grid needs at least one finite point")
    if not (np.isfinite(margin_m) and margin_m >= 0):
        raise InputError(f"margin_m must be >= 0, got {margin_m!r}")
    lo = p.min(axis=0) - margin_m
    hi = p.max(axis=0) + margin_m
    if aligned:
        lo = np.floor(lo * cells_per_m) / cells_per_m
        hi = np.ceil(hi * cells_per_m) / cells_per_m
    hi = np.maximum(hi, lo + 1.0 / cells_per_m)  # a single point still gets one cell
    return Grid.around(x_min_m=lo[0], y_min_m=lo[1], x_max_m=hi[0], y_max_m=hi[1],
                       cells_per_m=cells_per_m)
