"""A regular 2D grid over the ground plane, shared by blind-spot maps, q(x) and occupancy maps.

Cells are indexed ``[iy, ix]`` (row = y, column = x), so a grid array has shape ``(ny, nx)``
and plots with ``imshow(origin="lower", extent=grid.extent)``. D4.3 uses 8 cells/m.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from crowdkit.errors import InputError


@dataclass(frozen=True)
class Grid:
    """Axis-aligned grid: lower-left corner (x_min_m, y_min_m), ``nx`` x ``ny`` square cells."""

    x_min_m: float
    y_min_m: float
    nx: int
    ny: int
    cells_per_m: float = 8.0

    def __post_init__(self) -> None:
        if self.nx <= 0 or self.ny <= 0 or not self.cells_per_m > 0:
            raise InputError(f"grid needs nx, ny > 0 and cells_per_m > 0, got {self}")

    @classmethod
    def around(cls, *, x_min_m: float, y_min_m: float, x_max_m: float, y_max_m: float,
               cells_per_m: float = 8.0) -> Grid:
        """The smallest grid of this resolution that covers the box
        [x_min, x_max] x [y_min, y_max]."""
        if not (np.isfinite([x_min_m, y_min_m, x_max_m, y_max_m]).all()
                and x_max_m > x_min_m and y_max_m > y_min_m):
            raise InputError(f"invalid grid box x[{x_min_m}, {x_max_m}] y[{y_min_m}, {y_max_m}]")
        nx = int(np.ceil((x_max_m - x_min_m) * cells_per_m - 1e-9))
        ny = int(np.ceil((y_max_m - y_min_m) * cells_per_m - 1e-9))
        return cls(float(x_min_m), float(y_min_m), max(nx, 1), max(ny, 1), float(cells_per_m))

    @property
    def cell_m(self) -> float:
        return 1.0 / self.cells_per_m

    @property
    def shape(self) -> tuple[int, int]:
        return (self.ny, self.nx)

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """(x_min, x_max, y_min, y_max) in metres, for matplotlib."""
        return (self.x_min_m, self.x_min_m + self.nx * self.cell_m,
                self.y_min_m, self.y_min_m + self.ny * self.cell_m)

    def centers(self) -> tuple[np.ndarray, np.ndarray]:
        """Cell-centre coordinates as two (ny, nx) arrays (X, Y) in metres."""
        xs = self.x_min_m + (np.arange(self.nx) + 0.5) * self.cell_m
        ys = self.y_min_m + (np.arange(self.ny) + 0.5) * self.cell_m
        return np.meshgrid(xs, ys)

    def cell_of(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(iy, ix, inside) of points (n, 2); ``inside`` is False for points off the grid."""
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        ix = np.floor((p[:, 0] - self.x_min_m) * self.cells_per_m).astype(np.int64)
        iy = np.floor((p[:, 1] - self.y_min_m) * self.cells_per_m).astype(np.int64)
        inside = (ix >= 0) & (ix < self.nx) & (iy >= 0) & (iy < self.ny)
        return iy, ix, inside
