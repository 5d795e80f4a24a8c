"""The robot's sensor settings, the choice of robots and the scene-clipped window."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from crowdkit.errors import InputError
from crowdkit.io import read_trajectories
from crowdkit.sensing import LidarSensor, choose_robots, scene_grid, sense_crowd, window_grid

ETH = Path(__file__).resolve().parents[2] / "datasets" / "eth" / "seq_eth" / "obsmat.txt"


@pytest.fixture(scope="module")
def eth():
    return read_trajectories(ETH, format="eth_obsmat")


def test_choose_robots_all_test_sample_and_cap(eth):
    first = eth.groupby("agent_id")["frame"].min().sort_values(kind="stable").index.to_numpy()
    np.testing.assert_array_equal(choose_robots(eth, robots="all"), first)
    test = choose_robots(eth, robots="test", test_fraction=0.3)
    np.testing.assert_array_equal(test, first[int(np.floor(0.7 * first.size)):])
    assert len(choose_robots(eth, robots="test", max_robots=3)) == 3
    a = choose_robots(eth, robots=5, seed=1)
    assert len(a) == 5 and np.all(np.diff(a) > 0) and set(a) <= set(first)
    np.testing.assert_array_equal(a, choose_robots(eth, robots=5, seed=1))
    assert not np.array_equal(a, choose_robots(eth, robots=5, seed=2))


@pytest.mark.parametrize("kwargs, argument", [
    ({"robots": "some"}, "robots"), ({"robots": 0}, "robots"), ({"robots": True}, "robots"),
    ({"robots": "test", "test_fraction": 1.5}, "test_fraction"),
    ({"max_robots": -1}, "max_robots"),
])
def test_choose_robots_names_the_bad_argument(eth, kwargs, argument):
    with pytest.raises(InputError) as err:
        choose_robots(eth, **kwargs)
    assert err.value.argument == argument


@pytest.mark.parametrize("field, value", [
    ("body", "box"), ("body_radius_m", 0.0), ("n_rays", 0), ("fov_deg", 400.0),
    ("range_min_m", -1.0), ("range_max_m", 0.01), ("min_hits", 0), ("leg_radius_m", 0.0),
    ("leg_spacing_m", -0.1), ("stride_m", float("nan")), ("swing_m", -0.01),
])
def test_lidar_sensor_names_the_bad_field(field, value):
    with pytest.raises(InputError) as err:
        LidarSensor(**{field: value})
    assert err.value.argument == field


def test_lidar_sensor_drives_sense_crowd(eth):
    rid = int(eth["agent_id"].value_counts().idxmax())
    frames = np.sort(eth.loc[eth["agent_id"] == rid, "frame"].to_numpy())[:3]
    legs = LidarSensor(n_rays=90, range_max_m=4.0, swing_m=0.1)  # default body: legs
    got = sense_crowd(eth, robot_id=rid, frames=frames, **legs.sense_kwargs())
    want = sense_crowd(eth, robot_id=rid, frames=frames, n_rays=90, range_max=4.0, body="legs",
                       legs={"swing_m": 0.1})
    assert got.equals(want)
    circle = LidarSensor(body="circle", n_rays=90, range_max_m=4.0)
    got = sense_crowd(eth, robot_id=rid, frames=frames, **circle.sense_kwargs())
    want = sense_crowd(eth, robot_id=rid, frames=frames, n_rays=90, range_max=4.0)
    assert got.equals(want)
    assert not got.loc[got["distance_m"] > 4.0 + 0.25, "in_range"].any()


def test_window_clipped_to_the_scene_stays_on_the_lattice():
    scene = scene_grid(points=[[0.0, 0.0], [10.0, 3.0]], margin_m=0.5, cells_per_m=8.0)
    free = window_grid(origin=(5.0, 1.5), half_size_m=2.0)
    assert free.extent == (3.0, 7.0, -0.5, 3.5)
    clipped = window_grid(origin=(5.0, 1.5), half_size_m=8.5, clip_to=scene)
    assert clipped.extent == scene.extent
    corner = window_grid(origin=(0.03, 0.0), half_size_m=2.0, clip_to=scene)
    x0, x1, y0, y1 = corner.extent
    assert (x0, y0) == (scene.x_min_m, scene.y_min_m) and x1 == 2.125 and y1 == 2.0
    outside = window_grid(origin=(30.0, 30.0), half_size_m=1.0, clip_to=scene)
    assert outside.nx >= 1 and outside.ny >= 1
