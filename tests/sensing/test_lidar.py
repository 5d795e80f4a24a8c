"""Ray casting: exact answers on hand-computed cases and against a brute-force caster."""

from __future__ import annotations

import numpy as np
import pytest

from crowdkit.errors import InputError
from crowdkit.sensing.lidar import NO_HIT, WALL_HIT, leg_bodies, lidar_scan

N = 720
STEP = 2 * np.pi / N


def _wrap(a):
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


def _ray_angles(heading, n=N, fov=2 * np.pi):
    return heading - fov / 2 + np.arange(n) * fov / n


def _analytic_rays(c, r, heading=0.0, origin=(0.0, 0.0)):
    """Indices of the rays within asin(r/d) of the direction to the circle centre."""
    w = np.asarray(c, float) - origin
    d = np.hypot(*w)
    rel = _wrap(_ray_angles(heading) - np.arctan2(w[1], w[0]))
    return np.flatnonzero(np.abs(rel) < np.arcsin(r / d)), rel, d


def _brute_force(origin, heading, centers, radii, owners, segments, rmin, rmax):
    """Every ray against every circle and wall, with numpy; returns ranges, kinds, alone."""
    th = _ray_angles(heading)
    u = np.column_stack((np.cos(th), np.sin(th)))
    w = centers - origin
    b = u @ w.T
    cc = (w ** 2).sum(1) - radii ** 2
    disc = b ** 2 - cc
    with np.errstate(invalid="ignore"):
        t1 = b - np.sqrt(disc)
    ok = (disc > 0) & (b > 0) & (cc > 0) & (t1 >= rmin) & (t1 <= rmax)
    tc = np.where(ok, t1, np.inf)
    n_bodies = owners.max() + 1
    alone = np.array([ok[:, owners == i].any(1).sum() for i in range(n_bodies)])
    best = tc.argmin(1)
    rng = tc[np.arange(N), best]
    kind = np.where(np.isfinite(rng), owners[best], NO_HIT)
    for x0, y0, x1, y1 in segments:
        a = np.array([x0, y0]) - origin
        e = np.array([x1 - x0, y1 - y0])
        den = u[:, 0] * e[1] - u[:, 1] * e[0]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (a[0] * e[1] - a[1] * e[0]) / den
            s = (a[0] * u[:, 1] - a[1] * u[:, 0]) / den
        hit = (den != 0) & (s >= 0) & (s <= 1) & (t >= rmin) & (t <= rmax) & (t < rng)
        rng = np.where(hit, t, rng)
        kind = np.where(hit, WALL_HIT, kind)
    return np.where(np.isfinite(rng), rng, rmax), kind, alone


@pytest.mark.parametrize("c, heading", [((3.0, 0.7), 0.0), ((-2.0, -0.05), 1.1),
                                        ((-4.0, 0.013), -2.5), ((0.4, 1.7), 0.3)])
def test_one_circle_is_hit_by_the_analytic_number_of_rays(c, heading):
    r = 0.25
    idx, rel, d = _analytic_rays(c, r, heading)
    s = lidar_scan(origin=(0, 0), heading=heading, centers=[c], radii=r)
    assert idx.size > 0
    assert s.alone_hits[0] == idx.size == s.hits[0]
    np.testing.assert_array_equal(np.flatnonzero(s.hit_kind == 0), idx)
    # the range of each hit ray is the entry distance d cos(a) - sqrt(r^2 - d^2 sin^2 a)
    a = rel[idx]
    np.testing.assert_allclose(s.ranges[idx], d * np.cos(a) - np.sqrt(r**2 - (d * np.sin(a))**2),
                               rtol=0, atol=1e-12)
    miss = np.setdiff1d(np.arange(N), idx)
    assert (s.hit_kind[miss] == NO_HIT).all() and (s.ranges[miss] == 8.0).all()


def test_circle_behind_a_bigger_one_is_fully_occluded():
    front, back = (2.0, 0.1), (4.0, 0.2)  # the back one subtends asin(.25/4) < asin(.25/2)
    s = lidar_scan(origin=(0, 0), heading=0.0, centers=[front, back], radii=0.25)
    idx_back, _, _ = _analytic_rays(back, 0.25)
    idx_front, _, _ = _analytic_rays(front, 0.25)
    assert set(idx_back) < set(idx_front)
    assert s.hits.tolist() == [idx_front.size, 0]
    assert s.alone_hits.tolist() == [idx_front.size, idx_back.size]


def test_wall_segment_blocks_what_lies_behind_it():
    wall = [[2.0, -1.0, 2.0, 1.0]]
    s = lidar_scan(origin=(0, 0), heading=0.0, centers=[(4.0, 0.0), (4.0, 3.0)], radii=0.25,
                   segments=wall)
    idx_blocked, _, _ = _analytic_rays((4.0, 0.0), 0.25)
    assert s.hits[0] == 0 and s.alone_hits[0] == idx_blocked.size
    assert s.hits[1] == s.alone_hits[1] > 0  # beside the wall: seen
    th = _ray_angles(0.0)
    on_wall = (np.cos(th) > 0) & (np.abs(np.tan(th) * 2.0) <= 1.0)
    np.testing.assert_array_equal(s.hit_kind == WALL_HIT, on_wall)
    np.testing.assert_allclose(s.ranges[on_wall], 2.0 / np.cos(th[on_wall]), atol=1e-12)
    # (S, 2, 2) walls are the same walls
    s2 = lidar_scan(origin=(0, 0), heading=0.0, centers=[(4.0, 0.0), (4.0, 3.0)],
                    segments=np.array(wall).reshape(1, 2, 2))
    np.testing.assert_array_equal(s.ranges, s2.ranges)


def test_range_max_cuts_far_bodies_and_far_entry_points():
    far = lidar_scan(origin=(0, 0), heading=0.0, centers=[(8.3, 0.0)], radii=0.25)
    assert far.alone_hits[0] == 0 and far.hits[0] == 0 and (far.ranges == 8.0).all()
    # d = 8.2: the central rays enter at 7.95 m, the grazing ones (1.5 deg off) at 8.07 m
    d, r = 8.2, 0.25
    idx, rel, _ = _analytic_rays((d, 0.0), r)
    entry = d * np.cos(rel[idx]) - np.sqrt(r**2 - (d * np.sin(rel[idx]))**2)
    s = lidar_scan(origin=(0, 0), heading=0.0, centers=[(d, 0.0)], radii=r)
    assert 0 < s.hits[0] == (entry <= 8.0).sum() < idx.size
    assert (s.ranges <= 8.0).all()
    # the reference rule (exit point within range too) sees nothing of it
    s_ref = lidar_scan(origin=(0, 0), heading=0.0, centers=[(d, 0.0)], radii=r,
                       exit_in_range=True)
    assert s_ref.alone_hits[0] == 0


def test_range_min_dead_zone_and_body_containing_the_sensor_are_transparent():
    wall_in_dead_zone = [[0.03, -0.03, 0.03, 0.03]]  # every point of it within 0.043 m
    s = lidar_scan(origin=(0, 0), heading=0.0, centers=[(2.0, 0.0)], radii=0.25,
                   segments=wall_in_dead_zone)
    idx, _, _ = _analytic_rays((2.0, 0.0), 0.25)
    assert s.hits[0] == idx.size and not (s.hit_kind == WALL_HIT).any()
    inside = lidar_scan(origin=(0, 0), heading=0.0, centers=[(0.1, 0.0), (2.0, 0.0)],
                        radii=0.25)
    assert inside.alone_hits[0] == 0 and inside.hits[0] == 0
    assert inside.hits[1] == idx.size
    assert (inside.ranges >= 0.05).all()


def test_heading_rotates_the_scan():
    rng = np.random.default_rng(3)
    c = rng.uniform(-6, 6, (30, 2))
    h = 0.7
    s0 = lidar_scan(origin=(0, 0), heading=0.0, centers=c)
    rot = np.array([[np.cos(h), -np.sin(h)], [np.sin(h), np.cos(h)]])
    s1 = lidar_scan(origin=(0, 0), heading=h, centers=c @ rot.T)
    np.testing.assert_allclose(s1.angles, h - np.pi + np.arange(N) * STEP, atol=1e-12)
    np.testing.assert_array_equal(s1.hit_kind, s0.hit_kind)
    np.testing.assert_allclose(s1.ranges, s0.ranges, atol=1e-9)
    np.testing.assert_array_equal(s1.alone_hits, s0.alone_hits)


def test_field_of_view_limits_the_rays():
    s = lidar_scan(origin=(0, 0), heading=0.0, centers=[(3.0, 0.0), (-3.0, 0.0)],
                   fov_deg=180.0, n_rays=360)
    assert s.angles[0] == pytest.approx(-np.pi / 2) and s.angles[-1] < np.pi / 2
    assert s.alone_hits[0] > 0 and s.alone_hits[1] == 0


def test_matches_brute_force_on_random_crowds_with_walls_and_legs():
    rng = np.random.default_rng(11)
    for trial in range(20):
        origin = rng.uniform(-1, 1, 2)
        heading = rng.uniform(-np.pi, np.pi)
        n = int(rng.integers(1, 60))
        p = origin + rng.uniform(-9, 9, (n, 2))
        if trial % 2:
            b = leg_bodies(positions=p, headings=rng.uniform(-np.pi, np.pi, n),
                           walked_m=rng.uniform(0, 10, n))
            perm = rng.permutation(2 * n)  # a body's circles need not be contiguous
            centers, radii, owners = b.centers[perm], b.radii[perm], b.owners[perm]
        else:
            centers, radii, owners = p, rng.uniform(0.1, 0.4, n), np.arange(n)
        seg = np.column_stack((origin + rng.uniform(-8, 8, (3, 2)),
                               origin + rng.uniform(-8, 8, (3, 2))))
        s = lidar_scan(origin=origin, heading=heading, centers=centers, radii=radii,
                       owners=owners, segments=seg)
        rng_bf, kind_bf, alone_bf = _brute_force(origin, heading, centers, np.broadcast_to(
            radii, (len(centers),)), owners, seg, 0.05, 8.0)
        np.testing.assert_allclose(s.ranges, rng_bf, atol=1e-9)
        np.testing.assert_array_equal(s.hit_kind, kind_bf)
        np.testing.assert_array_equal(s.alone_hits, alone_bf)
        assert (s.hits <= s.alone_hits).all()


def test_legs_model_geometry():
    b = leg_bodies(positions=[(1.0, 2.0)], headings=[np.pi / 2], walked_m=[0.35],
                   stride_m=1.4, swing_m=0.15)
    left, right = b.centers
    # walking along +y: legs 0.25 m apart in x, swung +-0.15 m along y (quarter stride)
    np.testing.assert_allclose(left, (1.0 - 0.125, 2.15), atol=1e-12)
    np.testing.assert_allclose(right, (1.0 + 0.125, 1.85), atol=1e-12)
    assert b.owners.tolist() == [0, 0] and b.n_bodies == 1 and (b.radii == 0.06).all()


def test_scan_of_no_body_is_all_misses():
    s = lidar_scan(origin=(0, 0), heading=0.0, centers=np.zeros((0, 2)))
    assert s.n_bodies == 0 and (s.hit_kind == NO_HIT).all() and (s.ranges == 8.0).all()


@pytest.mark.parametrize("kwargs, word", [
    (dict(origin=(np.nan, 0.0)), "origin"),
    (dict(centers=[(1.0, np.nan)]), "centers"),
    (dict(radii=0.0), "radii"),
    (dict(n_rays=0), "n_rays"),
    (dict(fov_deg=400.0), "fov_deg"),
    (dict(range_min=8.0, range_max=8.0), "range_min"),
    (dict(segments=[[0, 0, 1]]), "segments"),
    (dict(owners=[-1]), "owners"),
])
def test_bad_input_is_an_input_error(kwargs, word):
    args = dict(origin=(0.0, 0.0), heading=0.0, centers=[(1.0, 0.0)]) | kwargs
    with pytest.raises(InputError, match=word):
        lidar_scan(**args)


def test_range_noise_and_dropped_returns_are_seeded_and_bounded():
    centers = np.array([[3.0, 0.0], [0.0, 5.0]])
    exact = lidar_scan(origin=(0.0, 0.0), heading=0.0, centers=centers)
    noisy = lidar_scan(origin=(0.0, 0.0), heading=0.0, centers=centers, range_noise_m=0.02,
                       dropout=0.2, seed=3)
    again = lidar_scan(origin=(0.0, 0.0), heading=0.0, centers=centers, range_noise_m=0.02,
                       dropout=0.2, seed=3)
    np.testing.assert_array_equal(noisy.ranges, again.ranges)
    ret = exact.hit_kind >= 0
    kept = ret & (noisy.hit_kind >= 0)
    lost = ret & (noisy.hit_kind == NO_HIT)
    assert 0 < lost.sum() < ret.sum()                      # some returns dropped, not all
    np.testing.assert_array_equal(noisy.ranges[lost], 8.0)  # a dropped return reads as a miss
    err = noisy.ranges[kept] - exact.ranges[kept]
    assert 0.01 < err.std() < 0.03 and abs(err.mean()) < 0.01
    np.testing.assert_array_equal(noisy.ranges[~ret], exact.ranges[~ret])
    np.testing.assert_array_equal(noisy.alone_hits, exact.alone_hits)  # denominators stay exact


@pytest.mark.parametrize("kw, match", [({"range_noise_m": -0.01}, "range_noise_m"),
                                       ({"dropout": 1.0}, "dropout"),
                                       ({"dropout": float("nan")}, "dropout")])
def test_bad_realism_values_name_the_argument(kw, match):
    with pytest.raises(InputError, match=match):
        lidar_scan(origin=(0.0, 0.0), heading=0.0, centers=[[3.0, 0.0]], **kw)
