"""The compiled per-step geometry of the episode loop against its numpy definitions and by hand."""

import math

import numpy as np

from crowdkit.challenge.controllers._kernels import _ramp_wall_ttc, _wall_ttc, rvo_times
from crowdkit.challenge.metrics import _wrap, step_contact
from crowdkit.geometry import min_seg_dist, seg_dist, segment_touch, swept_distance

WALL = np.array([[0.8, -1.0, 0.8, 1.0]])  # a vertical wall x = 0.8, |y| ≤ 1


def _touch_by_sampling(p0, d, r, segs, n_samples=8, n_bisect=20):
    """segment_touch's definition with numpy: the first of the samples s = i/n where the disk is
    within r of an edge it got closer to, then bisection inside that interval."""
    d0 = seg_dist(p0, segs)
    s = np.linspace(0.0, 1.0, n_samples + 1)[1:]
    dist = seg_dist(p0 + s[:, None] * d, segs)
    hit = ((dist < r) & (dist < d0 - 1e-12)).any(axis=1)
    if not hit.any():
        return np.inf
    i = int(np.flatnonzero(hit)[0])
    lo, hi = (s[i - 1] if i else 0.0), s[i]
    for _ in range(n_bisect):
        m = 0.5 * (lo + hi)
        dm = seg_dist(p0 + m * d, segs)
        if ((dm < r) & (dm < d0 - 1e-12)).any():
            hi = m
        else:
            lo = m
    return lo


def test_segment_touch_by_hand():
    # a disk of radius 0.3 moving 1 m towards the wall touches it after 0.5 m
    s = segment_touch(np.zeros(2), np.array([1.0, 0.0]), 0.3, WALL)
    assert 0.5 - 2 ** -20 < s <= 0.5
    # touching already: sliding along the wall or leaving it is free
    assert segment_touch(np.array([0.5, 0.0]), np.array([0.0, 1.0]), 0.3, WALL) == np.inf
    assert segment_touch(np.array([0.5, 0.0]), np.array([-1.0, 0.0]), 0.3, WALL) == np.inf
    assert segment_touch(np.zeros(2), np.array([1.0, 0.0]), 0.3, np.zeros((0, 4))) == np.inf


def test_segment_touch_equals_its_sampled_definition():
    rng = np.random.default_rng(3)
    segs = np.vstack([rng.uniform(-2, 2, (6, 4)), [[0.5, 0.5, 0.5, 0.5]]])  # with a point
    found = 0
    for _ in range(400):
        p0 = rng.uniform(-2, 2, 2)
        d = rng.normal(size=2)
        got = segment_touch(p0, d, 0.3, segs)
        assert got == _touch_by_sampling(p0, d, 0.3, segs)
        found += np.isfinite(got)
    assert found > 50  # the check covers touches, not only free moves


def test_min_seg_dist_equals_seg_dist():
    rng = np.random.default_rng(4)
    segs = rng.uniform(-3, 3, (9, 4))
    for p in rng.uniform(-4, 4, (200, 2)):
        assert min_seg_dist(p[0], p[1], segs) == seg_dist(p, segs).min()
    assert min_seg_dist(0.0, 0.0, np.zeros((0, 4))) == np.inf


def test_step_contact_is_the_swept_clearance():
    rng = np.random.default_rng(5)
    contacts = 0
    for torus in (None, (12.0, 8.0)):
        size = np.zeros(2) if torus is None else np.asarray(torus)
        for _ in range(300):
            p0, dp = rng.uniform(-6, 6, 2), rng.normal(size=2) * 0.15
            q0 = rng.uniform(-6, 6, (4, 2))
            q1 = q0 + rng.normal(size=(4, 2)) * 0.15
            if torus is not None:  # wrapped as the simulator does: some steps cross the seam
                q1 = (q1 + size / 2) % size - size / 2
            radius = np.full(4, 0.55)
            d, _ = swept_distance(_wrap(q0 - p0, torus), _wrap(q1 - q0, torus) - dp)
            want = bool((d - radius < 0).any())
            assert step_contact(p0, dp, q0, q1, radius, size) == want
            contacts += want
    assert contacts > 10


def test_rvo_wall_time_counts_an_edge_at_the_reach_of_the_horizon():
    """Constant velocity (no drive ramp), no people: the wall time to an edge at a gap of 2.9 m
    is 2.9 m / speed, reported within the 3 s obstacle horizon and +inf beyond it."""
    r = 0.35
    segs = np.array([[2.9 + r, -3.0, 2.9 + r, 3.0]])
    cand = np.array([[1.0, 0.0], [0.97, 0.0], [0.96, 0.0], [-1.0, 0.0]])
    no = np.zeros((0, 2))
    _, to, _, _, _ = rvo_times(cand, cand.copy(), np.zeros(2), np.zeros(2), no, no, np.zeros(0),
                               np.zeros(0, dtype=bool), True, segs, r, np.inf, 0.1, 5.0, 3.0)
    np.testing.assert_allclose(to[:2], [2.9, 2.9 / 0.97], rtol=1e-12)
    assert np.isinf(to[2:]).all()  # 3.02 s: after the horizon; moving away: never


def _ramp_wall_every_edge(x, y, v0, target, r, segs, step, dt):
    """The drive-ramp wall time over every edge at every step (the definition)."""
    dvx, dvy = target[0] - v0[0], target[1] - v0[1]
    n_dv = math.sqrt(dvx * dvx + dvy * dvy)  # the kernel's arithmetic, in the kernel's order
    n = math.ceil(n_dv / step - 1e-9)
    t0 = 0.0
    for k in range(1, n + 1):
        f = min(k * step / n_dv, 1.0)
        vx, vy = v0[0] + f * dvx, v0[1] + f * dvy
        t = _wall_ttc(x, y, vx, vy, r, segs)[0]
        if k == n or t <= dt:
            return t0 + t
        x, y, t0 = x + vx * dt, y + vy * dt, t0 + dt
    return np.inf


def test_rvo_ramp_wall_time_looks_only_at_edges_that_can_matter():
    """The ramp's pruned edge lists give the time over every edge, up to the horizon t_max:
    random edges around a robot ramping from v_c to a random target (a_max Δt = 0.1 m/s)."""
    rng = np.random.default_rng(3)
    r, dt, step, t_max = 0.4, 0.1, 0.1, 3.0
    checked = 0
    for _ in range(300):
        a = rng.uniform(-3, 3, (12, 2))
        segs = np.hstack([a, a + rng.uniform(-1, 1, (12, 2))])
        d = np.array([min_seg_dist(0.0, 0.0, s[None]) for s in segs])
        segs, gaps = segs[np.argsort(d)], np.sort(d) - r
        v0, target = rng.uniform(-1, 1, 2), rng.uniform(-1.5, 1.5, 2)
        want = _ramp_wall_every_edge(0.0, 0.0, v0, target, r, segs, step, dt)
        got = _ramp_wall_ttc(0.0, 0.0, v0[0], v0[1], target[0], target[1], r, segs, gaps, step,
                             dt, t_max)
        if want <= t_max:
            assert got == want
            checked += 1
        else:
            assert got > t_max
    assert checked > 50


def test_rvo_collision_times_skip_only_people_who_cannot_matter():
    """rvo_times against every pair's drive-ramp time (_ramp_ttc, the kernel's own rule, no
    skip): random crowds within 6 m moving every way, candidates over the speed disk, the
    reciprocal ramp for people who move; the skip may only drop times beyond the horizon."""
    from crowdkit.challenge.controllers._kernels import _ramp_ttc

    rng = np.random.default_rng(5)
    dt, step, horizon, obst_horizon = 0.1, 0.1, 5.0, 3.0
    skipped_matter = 0
    for _ in range(40):
        n = 25
        rel = rng.uniform(-6, 6, (n, 2))
        pv = rng.normal(0, 1.0, (n, 2)) * (rng.random(n) > 0.2)[:, None]
        radius = np.full(n, 0.66)
        moving = np.hypot(pv[:, 0], pv[:, 1]) > 0.1
        vc = rng.uniform(-0.7, 0.7, 2)
        ang = rng.uniform(0, 2 * np.pi, 30)
        cand = np.column_stack([np.cos(ang), np.sin(ang)]) * rng.uniform(0, 1, 30)[:, None]
        tc, to, *_ = rvo_times(cand, cand.copy(), vc, np.zeros(2), rel, pv, radius, moving, True,
                               np.zeros((0, 4)), 0.36, step, dt, horizon, obst_horizon)
        for c, (vx, vy) in enumerate(cand):
            want_c, want_o = np.inf, np.inf
            for j in range(n):
                tx, ty = (2 * vx - vc[0], 2 * vy - vc[1]) if moving[j] else (vx, vy)
                t = _ramp_ttc(-rel[j, 0], -rel[j, 1], vc[0], vc[1], tx, ty, pv[j, 0], pv[j, 1],
                              radius[j], 2 * step if moving[j] else step, dt, np.inf)
                if moving[j]:
                    want_c = min(want_c, t)
                else:
                    want_o = min(want_o, t)
            assert tc[c] == (want_c if want_c <= horizon else np.inf)
            assert to[c] == (want_o if want_o <= obst_horizon else np.inf)
            skipped_matter += want_c <= horizon
    assert skipped_matter > 300  # most candidates meet somebody within the horizon


def test_compiled_step_helpers_equal_their_array_definitions():
    """The per-step helpers compiled for speed give the numpy definitions' values bit for bit:
    the nearest points of segments to one point, the drive limits, the preferred velocity, the
    people within a range and where the drive gets towards each candidate."""
    from crowdkit.challenge.controllers.base import _preferred, _within, limit_velocity
    from crowdkit.challenge.controllers.rvo import _drive_towards
    from crowdkit.geometry import nearest_on_segments

    rng = np.random.default_rng(7)
    for _ in range(300):
        segs = rng.normal(size=(6, 4)) * 4
        segs[0, 2:] = segs[0, :2]  # a pillar's point
        p = rng.normal(size=2) * 4
        a, b = segs[:, :2], segs[:, 2:]
        ab = b - a
        s = np.clip(np.einsum("kd,kd->k", p - a, ab) / np.maximum(np.einsum("kd,kd->k", ab, ab),
                                                                  1e-12), 0.0, 1.0)
        np.testing.assert_array_equal(nearest_on_segments(p, segs), a + s[:, None] * ab)
        np.testing.assert_array_equal(nearest_on_segments(p, segs),
                                      nearest_on_segments(p[None], segs)[0])

        cmd, vc = rng.normal(size=2) * 2, rng.normal(size=2)
        for vmax, amax, dt in ((1.0, 1.0, 0.1), (1.0, np.inf, 0.25), (0.5, 3.0, 0.1)):
            dv = cmd - vc
            n = np.hypot(*dv)
            if n > amax * dt:
                dv = dv * (amax * dt / n)
            v = vc + dv
            sp = np.hypot(*v)
            want = v * (vmax / sp) if sp > vmax else v
            np.testing.assert_array_equal(
                limit_velocity(cmd, v_current=vc, max_speed_mps=vmax, max_accel_mps2=amax,
                               dt_s=dt), want)
        assert np.all(limit_velocity([np.nan, 1.0], v_current=vc, max_speed_mps=9.0,
                                     max_accel_mps2=np.inf, dt_s=0.1) == 0.0)

        goal = p + rng.normal(size=2) * rng.choice([1e-10, 0.05, 3.0])
        for final, amax in ((False, 1.0), (True, 1.0), (True, np.inf)):
            d = goal - p
            dist = float(np.hypot(*d))
            speed = min(1.2, np.sqrt(2 * amax * dist)) if final else 1.2
            want = np.zeros(2) if dist < 1e-9 else d / dist * speed
            np.testing.assert_array_equal(_preferred(goal, p, 1.2, amax, final, 0.0), want)

        xy, pv, pr = rng.normal(size=(9, 2)) * 3, rng.normal(size=(9, 2)), rng.uniform(0.2, 0.3, 9)
        keep = np.hypot(*(xy - p).T) < 3.0
        for got, want in zip(_within(xy, pv, pr, p, 3.0), (xy[keep], pv[keep], pr[keep])):
            np.testing.assert_array_equal(got, want)

        cand = rng.normal(size=(20, 2))
        step, vmax = 0.1 * rng.uniform(0.5, 3.0), 1.0
        d = cand - vc
        nxt = vc + d * np.minimum(
            1.0, step / np.maximum(np.hypot(d[:, 0], d[:, 1]), 1e-300))[:, None]
        nxt *= np.minimum(1.0, vmax / np.maximum(np.hypot(nxt[:, 0], nxt[:, 1]), 1e-300))[:, None]
        np.testing.assert_array_equal(_drive_towards(cand, vc, step, vmax), nxt)
