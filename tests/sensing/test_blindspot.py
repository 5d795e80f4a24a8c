"""Blind-spot grid: hand-built case, an exact per-cell oracle, and the grid helpers."""

from __future__ import annotations

import numpy as np
import pytest

from crowdkit.errors import InputError
from crowdkit.grid import Grid
from crowdkit.sensing.blindspot import blind_spot_grid, scene_grid, window_grid
from crowdkit.sensing.lidar import lidar_scan


def _cell_of(grid, x, y):
    iy, ix, inside = grid.cell_of(np.array([[x, y]]))
    assert inside[0]
    return iy[0], ix[0]


def _oracle(scan, grid):
    """Visible iff some segment [origin, end) crosses the open cell with positive length.

    Liang-Barsky clipping of every ray against every cell (rays x cells, numpy).
    """
    x0, x1, y0, y1 = grid.extent
    xs = x0 + np.arange(grid.nx) * grid.cell_m
    ys = y0 + np.arange(grid.ny) * grid.cell_m
    cx, cy = np.meshgrid(xs, ys)
    cx, cy = cx.ravel(), cy.ravel()
    seen = np.zeros(cx.size, bool)
    for th, r in zip(scan.angles, scan.ranges):
        ux, uy = np.cos(th), np.sin(th)
        lo = np.zeros(cx.size)
        hi = np.full(cx.size, r)
        for o, u, a in ((scan.origin[0], ux, cx), (scan.origin[1], uy, cy)):
            ta, tb = (a - o) / u, (a + grid.cell_m - o) / u
            lo = np.maximum(lo, np.minimum(ta, tb))
            hi = np.minimum(hi, np.maximum(ta, tb))
        seen |= hi - lo > 1e-9
    return ~seen.reshape(grid.shape)


def test_single_circle_shadow_is_blind_and_robot_side_visible():
    grid = Grid.around(x_min_m=-10, y_min_m=-10, x_max_m=10, y_max_m=10, cells_per_m=8)
    s = lidar_scan(origin=(0.01, 0.02), heading=0.0, centers=[(3.0, 0.0)], radii=0.5)
    b = blind_spot_grid(scan=s, grid=grid)
    assert b.shape == grid.shape and b.dtype == bool
    assert not b[_cell_of(grid, 0.01, 0.02)]          # the robot's own cell
    assert not b[_cell_of(grid, 1.5, 0.0)]            # between robot and circle
    assert not b[_cell_of(grid, 2.55, 0.0)]           # the cell of the hit point itself
    assert not b[_cell_of(grid, -5.0, 3.0)]           # open space in range
    for x in (3.0, 4.0, 6.0, 7.9):                    # inside the body and its shadow
        assert b[_cell_of(grid, x, 0.0)]
    assert b[_cell_of(grid, 9.0, 0.0)] and b[_cell_of(grid, 0.0, -9.5)]  # beyond 8 m
    # cells seen are within range_max of the origin (cell corners can be up to one cell out)
    X, Y = grid.centers()
    assert (np.hypot(X - 0.01, Y - 0.02)[~b] < 8.0 + grid.cell_m).all()


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_matches_exact_oracle(seed):
    rng = np.random.default_rng(seed)
    origin = rng.uniform(-0.5, 0.5, 2)
    c = origin + rng.uniform(-5, 5, (12, 2))
    s = lidar_scan(origin=origin, heading=rng.uniform(-3, 3), centers=c, n_rays=90,
                   range_max=5.0, segments=[[-3, -4.1, 4, -3.3]])
    grid = Grid.around(x_min_m=-4.3, y_min_m=-3.9, x_max_m=4.6, y_max_m=4.1, cells_per_m=4)
    np.testing.assert_array_equal(blind_spot_grid(scan=s, grid=grid), _oracle(s, grid))


def test_origin_outside_the_grid_and_on_a_cell_corner():
    # a scene-wide grid that does not contain the robot: rays are clipped at its border
    s = lidar_scan(origin=(-2.0, 0.3), heading=0.1, centers=[(2.0, 0.4)], n_rays=240)
    grid = Grid.around(x_min_m=0, y_min_m=-1, x_max_m=3, y_max_m=2, cells_per_m=8)
    np.testing.assert_array_equal(blind_spot_grid(scan=s, grid=grid), _oracle(s, grid))
    # the origin exactly on a cell corner of an aligned window
    s2 = lidar_scan(origin=(1.0, 1.0), heading=0.013, centers=[(2.0, 1.5)], n_rays=200)
    w = window_grid(origin=(1.0, 1.0), half_size_m=3.0, cells_per_m=8)
    np.testing.assert_array_equal(blind_spot_grid(scan=s2, grid=w), _oracle(s2, w))


def test_exact_traversal_finds_cells_that_one_percent_sampling_misses():
    # one ray grazing the corner of a cell: the 8 cm samples of the reference step over it
    grid = Grid.around(x_min_m=0, y_min_m=0, x_max_m=8, y_max_m=8, cells_per_m=8)
    s = lidar_scan(origin=(0.01, 0.0), heading=np.deg2rad(30.0), centers=np.zeros((0, 2)),
                   n_rays=1, fov_deg=1e-6)
    b = blind_spot_grid(scan=s, grid=grid)
    t = np.linspace(0, 8.0, 101)[:-1]
    pts = s.origin + t[:, None] * np.array([np.cos(s.angles[0]), np.sin(s.angles[0])])
    iy, ix, inside = grid.cell_of(pts)
    sampled = np.ones(grid.shape, bool)
    sampled[iy[inside], ix[inside]] = False
    assert (~b & sampled).sum() > 10          # cells we see that sampling would call blind
    assert not (b & ~sampled).any()           # and every sampled cell is seen here too
    np.testing.assert_array_equal(b, _oracle(s, grid))


def test_window_and_scene_grids():
    w = window_grid(origin=(1.03, -2.0), half_size_m=4.0, cells_per_m=8)
    assert w.x_min_m == pytest.approx(np.floor((1.03 - 4) * 8) / 8)
    assert w.extent[1] >= 1.03 + 4 and w.extent[0] <= 1.03 - 4
    assert (w.x_min_m * 8) == pytest.approx(round(w.x_min_m * 8))
    free = window_grid(origin=(1.03, -2.0), half_size_m=4.0, aligned=False)
    assert free.x_min_m == pytest.approx(-2.97) and free.shape == (64, 64)
    g = scene_grid(points=np.array([[0.0, 0.0], [3.0, 1.0]]), margin_m=0.5)
    assert g.extent == pytest.approx((-0.5, 3.5, -0.5, 1.5)) and g.shape == (16, 32)
    with pytest.raises(InputError, match="half_size_m"):
        window_grid(origin=(0, 0), half_size_m=0)
    with pytest.raises(InputError, match="finite point"):
        scene_grid(points=np.zeros((0, 2)))
    with pytest.raises(InputError, match="Grid"):
        blind_spot_grid(scan=lidar_scan(origin=(0, 0), heading=0, centers=[]), grid=(8, 8))
