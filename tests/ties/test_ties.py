"""Known answers of the tie classification (D4.3 2.2.5.1) on hand-built tracks."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from crowdkit import schema
from crowdkit.errors import InputError
from crowdkit.ties import TieParams, compute_ties, wrap_angle
from tests.ties._synth import make_traj, walker


def _frames(ties, i=None, j=None):
    t = ties
    if i is not None:
        t = t[(t.i == i) & (t.j == j)]
    return sorted(t.frame.unique().tolist())


# --------------------------------------------------------------------------- known geometry

def test_side_by_side_is_strong_at_plus_minus_90_deg():
    n = 48
    traj = make_traj({1: walker(n, x0=0, y0=0, vx=1.2, vy=0, rate_hz=16),
                      2: walker(n, x0=0, y0=1.0, vx=1.2, vy=0, rate_hz=16)})
    ties = compute_ties(traj)
    # W = 16 samples at 16 Hz: the first complete window ends at sample 15.
    assert _frames(ties) == list(range(15, n))
    assert len(ties) == 2 * (n - 15)
    assert (ties.tie == "strong").all()
    left = ties[ties.i == 1]  # agent 2 is on agent 1's left (+y while heading +x)
    right = ties[ties.i == 2]
    np.testing.assert_allclose(left.phi_rad, math.pi / 2, atol=1e-12)
    np.testing.assert_allclose(right.phi_rad, -math.pi / 2, atol=1e-12)
    np.testing.assert_allclose(left[["dx", "dy"]].to_numpy(), [[0.0, 1.0]] * len(left), atol=1e-12)
    np.testing.assert_allclose(ties.rho_m, 1.0, atol=1e-12)
    assert list(ties.columns) == ["dataset", "scene", "frame", "i", "j", "rho_m", "phi_rad",
                                  "dx", "dy", "tie"]
    assert (str(ties.tie.dtype) == "category"
            and list(ties.tie.cat.categories) == ["strong", "absent"])


def test_delta_is_rotated_into_agent_frame():
    # Agent 1 walks along +y (theta = 90 deg); agent 2 is 2 m ahead of it: delta = (2, 0).
    n = 20
    traj = make_traj({1: walker(n, x0=0, y0=0, vx=0, vy=1.0, rate_hz=16),
                      2: walker(n, x0=0, y0=2, vx=0, vy=1.0, rate_hz=16)})
    t12 = compute_ties(traj).query("i == 1")
    np.testing.assert_allclose(t12[["dx", "dy"]].to_numpy(), [[2.0, 0.0]] * len(t12), atol=1e-12)
    np.testing.assert_allclose(t12.phi_rad, 0.0, atol=1e-12)
    t21 = compute_ties(traj).query("i == 2")
    np.testing.assert_allclose(np.abs(t21.phi_rad), math.pi, atol=1e-12)  # behind


def test_head_on_crossing_gives_only_absent_ties_and_none_beyond_r_max():
    rate = 16
    n = 160  # 10 s: 12 m apart at t=0, closing at 2.4 m/s
    traj = make_traj({1: walker(n, x0=-6, y0=0, vx=1.2, vy=0, rate_hz=rate),
                      2: walker(n, x0=6, y0=0.5, vx=-1.2, vy=0, rate_hz=rate)})
    ties = compute_ties(traj)
    assert len(ties) > 0
    assert (ties.tie == "absent").all()
    # Condition (1): every sample of the window must be closer than 5 m.
    s = np.arange(n)
    d = np.hypot(12 - 2.4 * s / rate, 0.5)
    ok = np.array([k >= 15 and np.all(d[k - 15:k + 1] < 5.0) for k in range(n)])
    assert _frames(ties) == s[ok].tolist()


def test_pair_farther_than_r_max_has_no_tie():
    traj = make_traj({1: walker(40, x0=0, y0=0, vx=1, vy=0, rate_hz=16),
                      2: walker(40, x0=0, y0=5.5, vx=1, vy=0, rate_hz=16)})
    assert len(compute_ties(traj)) == 0
    # ... and exactly at r_max too: the test is strict (rho < r_max).
    traj = make_traj({1: walker(40, x0=0, y0=0, vx=1, vy=0, rate_hz=16),
                      2: walker(40, x0=0, y0=5.0, vx=1, vy=0, rate_hz=16)})
    assert len(compute_ties(traj)) == 0
    assert len(compute_ties(traj, params=TieParams(r_max_m=5.01))) > 0


def test_orientation_beyond_45_deg_is_absent():
    # Both creep at 1 cm/s, 1 m apart, headings 0 and 50 deg: the distance stays fixed to
    # within 2 cm over the window, so only condition (3) fails.
    n = 40
    a = math.radians(50)
    traj = make_traj({1: walker(n, x0=0, y0=0, vx=0.01, vy=0, rate_hz=16),
                      2: walker(n, x0=0, y0=1, vx=0.01 * math.cos(a), vy=0.01 * math.sin(a),
                                rate_hz=16)})
    ties = compute_ties(traj)
    assert len(ties) == 2 * (n - 15) and (ties.tie == "absent").all()
    ties = compute_ties(traj, params=TieParams(eps_theta_deg=55))
    assert (ties.tie == "strong").all()


# --------------------------------------------------------------------------- window length

@pytest.mark.parametrize("rate, w", [(2.5, 3), (16.0, 16), (25.0, 25)])
def test_window_adapts_to_rate(rate, w):
    assert TieParams().lag_samples(rate) == w - 1
    n = 4 * w + 10
    k = 2 * w  # agent 2 steps 0.6 m sideways between samples k-1 and k
    s = np.arange(n)
    y2 = np.where(s < k, 1.0, 1.6)
    traj = make_traj({1: (s, s / rate, np.zeros(n)), 2: (s, s / rate, y2)}, rate_hz=rate)
    ties = compute_ties(traj)
    absent = _frames(ties[ties.tie == "absent"], 1, 2)
    # Windows that contain both samples k-1 and k see |delta rho| = 0.6 m >= eps_l.
    # (sample k also has a 30 deg heading jump for agent 2, which stays < 45 deg)
    assert absent == list(range(k, k + w - 1))
    assert _frames(ties, 1, 2)[0] == w - 1


@pytest.mark.parametrize("rate, step", [(2.5, 10), (2.5, 6), (16.0, 1), (25.0, 1)])
def test_frame_step_and_time_from_attrs(rate, step):
    n = 20
    traj = make_traj({1: walker(n, x0=0, y0=0, vx=1, vy=0, rate_hz=rate),
                      2: walker(n, x0=0, y0=1, vx=1, vy=0, rate_hz=rate)},
                     rate_hz=rate, frame_step=step)
    lag = TieParams().lag_samples(rate)
    assert _frames(compute_ties(traj)) == [k * step for k in range(lag, n)]


def test_rate_override():
    traj = make_traj({1: walker(40, x0=0, y0=0, vx=1, vy=0, rate_hz=16),
                      2: walker(40, x0=0, y0=1, vx=1, vy=0, rate_hz=16)})
    assert _frames(compute_ties(traj, rate_hz=4.0))[0] == 3


def test_reference_windows():
    p = TieParams.reference()
    assert (p.window, p.bearing_tol_deg) == ("fps_half", 22.5)
    # prev_t = int(round(fps)) // 2, compare [-1] with [-prev_t]: lag prev_t - 1.
    assert p.lag_samples(16.0) == 7
    assert p.lag_samples(25.0) == 11
    assert p.lag_samples(2.5) == 0  # round(2.5) = 2 -> prev_t = 1
    assert TieParams(window="fps_quarter").lag_samples(16.0) == 3
    assert TieParams(window="fps_quarter").lag_samples(2.5) == 0


def test_reference_window_at_2_5_hz_ignores_distance_changes():
    # Parallel walkers that drift apart by 0.3 m per sample (0.75 m/s), same heading.
    n = 8
    s = np.arange(n)
    traj = make_traj({1: (s, s * 0.5, np.zeros(n)), 2: (s, s * 0.5, 1.0 + 0.3 * s)}, rate_hz=2.5)
    d43 = compute_ties(traj)
    ref = compute_ties(traj, params=TieParams(window="fps_half"))
    # D4.3 window (3 samples): rho varies by >= 0.6 m -> absent. Reference: lag 0 -> strong.
    assert len(d43) > 0 and (d43.tie == "absent").all()
    # Heading of 2 is atan2(0.75, 1.25) = 31 deg < 45 deg from agent 1's.
    assert (ref.tie == "strong").all()
    assert _frames(ref)[0] == 1  # lag 0: every sample with a heading is classified


def test_bearing_bound_option():
    # j keeps rho = 2 m but its bearing in i's frame turns by 30 deg per second.
    rate, n = 16.0, 40
    s = np.arange(n)
    t = s / rate
    phi = np.deg2rad(90 - 30 * t)
    xi = 3.0 * t
    traj = make_traj({1: (s, xi, np.zeros(n)), 2: (s, xi + 2 * np.cos(phi), 2 * np.sin(phi))},
                     rate_hz=rate)
    plain = compute_ties(traj)
    assert (plain.tie == "strong").all()
    bound = compute_ties(traj, params=TieParams(bearing_tol_deg=22.5))
    # Over the 15-sample window the bearing turns 28 deg > 22.5 deg: absent, for i = 1.
    assert (bound[bound.i == 1].tie == "absent").all()
    # With the fps//2 window (lag 7, 13 deg) it stays strong.
    ref = compute_ties(traj, params=TieParams.reference())
    assert (ref[ref.i == 1].tie == "strong").all()


# --------------------------------------------------------------------------- bad input

def test_zero_velocity_heading_rule():
    # Both walk side by side, then stop at sample k (positions constant from k on).
    rate, n, k = 16.0, 60, 30
    s = np.arange(n)
    x = np.minimum(s, k) / rate
    traj = make_traj({1: (s, x, np.zeros(n)), 2: (s, x, np.ones(n))}, rate_hz=rate)
    ties = compute_ties(traj)
    # v = 0 from sample k+1: the last defined heading (sample k) is used for 15 more samples.
    assert _frames(ties) == list(range(15, k + 16))
    assert (ties.tie == "strong").all()
    # A standing pair never has a heading: no tie at all.
    still = make_traj({1: (s, np.zeros(n), np.zeros(n)), 2: (s, np.zeros(n), np.ones(n))})
    assert len(compute_ties(still)) == 0
    # min_speed_mps turns slow motion into "undefined" as well.
    slow = make_traj({1: walker(n, x0=0, y0=0, vx=0.05, vy=0, rate_hz=rate),
                      2: walker(n, x0=0, y0=1, vx=0.05, vy=0, rate_hz=rate)})
    assert len(compute_ties(slow)) > 0
    assert len(compute_ties(slow, params=TieParams(min_speed_mps=0.1))) == 0


def test_single_agent_frames_and_empty_output():
    n = 30
    solo = make_traj({7: walker(n, x0=0, y0=0, vx=1, vy=0, rate_hz=16)})
    ties = compute_ties(solo)
    assert len(ties) == 0
    assert list(ties.columns) == ["dataset", "scene", "frame", "i", "j", "rho_m", "phi_rad",
                                  "dx", "dy", "tie"]
    # Agent 2 present only in the second half: ties only where both windows are complete.
    traj = make_traj({1: walker(n, x0=0, y0=0, vx=1, vy=0, rate_hz=16),
                      2: walker(16, x0=14 / 16, y0=1, vx=1, vy=0, rate_hz=16, start=14)})
    assert _frames(compute_ties(traj)) == [29]


def test_gap_in_track_skips_windows_containing_it():
    rate, n, gap = 16.0, 70, 30
    t1 = walker(n, x0=0, y0=0, vx=1, vy=0, rate_hz=rate)
    s, x, y = walker(n, x0=0, y0=1, vx=1, vy=0, rate_hz=rate)
    keep = s != gap
    traj = make_traj({1: t1, 2: (s[keep], x[keep], y[keep])}, rate_hz=rate)
    frames = _frames(compute_ties(traj))
    expected = [f for f in range(15, n) if not (f - 15 <= gap <= f)]
    assert frames == expected


def test_agent_and_frame_subsets():
    n = 30
    traj = make_traj({1: walker(n, x0=0, y0=0, vx=1, vy=0, rate_hz=16),
                      2: walker(n, x0=0, y0=1, vx=1, vy=0, rate_hz=16),
                      3: walker(n, x0=0, y0=2, vx=1, vy=0, rate_hz=16)})
    full = compute_ties(traj)
    assert len(full) == 6 * (n - 15)
    sub = compute_ties(traj, agent_ids=[1, 3])
    assert set(zip(sub.i, sub.j)) == {(1, 3), (3, 1)}
    at = compute_ties(traj, frames=[20, 25])
    assert _frames(at) == [20, 25]
    pd.testing.assert_frame_equal(at.reset_index(drop=True),
                                  full[full.frame.isin([20, 25])].reset_index(drop=True))


def test_multiple_scenes_are_independent():
    a = make_traj({1: walker(30, x0=0, y0=0, vx=1, vy=0, rate_hz=16),
                   2: walker(30, x0=0, y0=1, vx=1, vy=0, rate_hz=16)}, scene="a")
    b = make_traj({1: walker(30, x0=0, y0=0.5, vx=1, vy=0, rate_hz=16),
                   2: walker(30, x0=0, y0=1, vx=1, vy=0, rate_hz=16)}, scene="b")
    both = pd.concat([a, b], ignore_index=True)
    both.attrs = dict(a.attrs)
    ties = compute_ties(both)
    assert ties.groupby("scene", observed=True).size().to_dict() == {"a": 30, "b": 30}
    np.testing.assert_allclose(ties[ties.scene == "b"].rho_m, 0.5)


def test_bad_input_errors():
    traj = make_traj({1: walker(10, x0=0, y0=0, vx=1, vy=0, rate_hz=16)})
    with pytest.raises(InputError):
        compute_ties("not a table")
    no_rate = traj.copy()
    no_rate.attrs = {}
    with pytest.raises(InputError, match="dt_s"):
        compute_ties(no_rate)
    with pytest.raises(InputError, match="frame rate"):
        compute_ties(traj, rate_hz=0.0)
    with pytest.raises(InputError, match="lacks columns"):
        compute_ties(traj.drop(columns=["vx"]))
    with pytest.raises(InputError, match="r_max_m"):
        TieParams(r_max_m=-1)
    with pytest.raises(InputError, match="window"):
        TieParams(window="2s")
    with pytest.raises(InputError):
        compute_ties(traj, params={"r_max_m": 5})


# --------------------------------------------------------------------------- vectorised == loop

def _loop_ties(traj: pd.DataFrame, params: TieParams) -> set:
    """Per-pair Python loop written from the rules in the docstring (independent of the code)."""
    rate = 1.0 / traj.attrs[schema.META_DT]
    lag = params.lag_samples(rate)
    step = traj.attrs[schema.META_FPS] * traj.attrs[schema.META_DT]
    rec = {}
    for r in traj.itertuples(index=False):
        rec[(r.agent_id, int(round(r.frame / step)))] = (r.x, r.y, r.vx, r.vy)
    ids = sorted({a for a, _ in rec})
    samples = sorted({s for _, s in rec})

    def heading(a, s):
        for k in range(0, lag + 1):
            v = rec.get((a, s - k))
            if v is None:
                return None
            sp = math.hypot(v[2], v[3])
            if sp == sp and sp > params.min_speed_mps:
                return math.atan2(v[3], v[2])
        return None

    out = set()
    for s in samples:
        for i in ids:
            for j in ids:
                if i == j or any((a, s - k) not in rec for a in (i, j) for k in range(lag + 1)):
                    continue
                ti, tj = heading(i, s), heading(j, s)
                if ti is None or tj is None:
                    continue
                rh = [math.dist(rec[(i, s - k)][:2], rec[(j, s - k)][:2]) for k in range(lag + 1)]
                if params.window == "tc":
                    if max(rh) >= params.r_max_m:
                        continue
                    dist_ok = max(rh) - min(rh) < params.eps_l_m
                else:
                    if rh[0] >= params.r_max_m:
                        continue
                    dist_ok = abs(rh[0] - rh[-1]) < params.eps_l_m
                orient_ok = abs(float(wrap_angle(ti - tj))) < math.radians(params.eps_theta_deg)
                xi, yi = rec[(i, s)][:2]
                xj, yj = rec[(j, s)][:2]
                phi = float(wrap_angle(math.atan2(yj - yi, xj - xi) - ti))
                strong = dist_ok and orient_ok
                if params.bearing_tol_deg is not None:
                    to = heading(i, s - lag)
                    to = ti if to is None else to
                    xo, yo = rec[(i, s - lag)][:2]
                    xq, yq = rec[(j, s - lag)][:2]
                    po = math.atan2(yq - yo, xq - xo) - to
                    strong &= abs(float(wrap_angle(phi
                                                   - po))) < math.radians(params.bearing_tol_deg)
                out.add((int(s * step), i, j, round(phi, 9), "strong" if strong else "absent"))
    return out


@pytest.mark.parametrize("params", [TieParams(), TieParams.reference(),
                                    TieParams(bearing_tol_deg=22.5, min_speed_mps=0.3)])
def test_vectorised_matches_per_pair_loop(params):
    rng = np.random.default_rng(7)
    rate, n = 16.0, 60
    tracks = {}
    for a in range(9):
        start = int(rng.integers(0, 20))
        length = int(rng.integers(20, n - start + 1))
        s = np.arange(start, start + length)
        v = rng.normal([1.0, 0.0], 0.4, size=(length, 2)).cumsum(axis=0) / 8 / rate
        x0 = rng.uniform(0, 6, size=2)
        if a == 3:  # a standing agent: heading undefined
            v[:] = 0
        keep = np.ones(length, bool)
        if a == 5:  # a gap
            keep[10] = False
        tracks[a] = (s[keep], x0[0] + v[keep, 0] * 10, x0[1] + v[keep, 1] * 3)
    traj = make_traj(tracks, rate_hz=rate, frame_step=2)
    got = compute_ties(traj, params=params)
    have = {(int(f), int(i), int(j), round(float(p), 9), str(t))
            for f, i, j, p, t in zip(got.frame, got.i, got.j, got.phi_rad, got.tie)}
    want = _loop_ties(traj, params)
    assert len(want) > 50 and {w[-1] for w in want} == {"strong", "absent"}
    assert have == want
    assert len(got) == len(have)
