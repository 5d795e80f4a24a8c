"""Each cost function against values computed by hand from its formula."""

from __future__ import annotations

import math

import numpy as np
import pytest

from crowdkit.sim.costs import REGISTRY
from crowdkit.sim.costs.karamouzas import D_MID, D_MIN, max_deviation_angle
from tests.sim._helpers import SEL0, cand, make_ctx


def test_registry_has_all_umans_functions():
    assert set(REGISTRY) == {"GoalReachingForce", "SocialForcesAvoidance", "PowerLaw", "ORCA",
                             "RVO",
                             "PLEdestrians", "Karamouzas", "Moussaid", "TtcaDca", "FOEAvoidance",
                             "Paris", "VanToll", "RandomFunction"}


def test_goal_reaching_force_cost_and_gradient():
    ctx = make_ctx([0, 0], [0.3, 0], [1.3, 0], tau=0.5, dt=0.1)
    f = REGISTRY["GoalReachingForce"]()
    # F = (1.3 - 0.3)/0.5 = 2 → v_t = 0.3 + 2·0.1 = 0.5; C(0) = ½·0.25/0.1
    assert f.cost(ctx, SEL0, cand([0, 0]))[0, 0] == pytest.approx(1.25)
    np.testing.assert_allclose(f.gradient(ctx, SEL0), [[-2.0, 0.0]])
    np.testing.assert_allclose(f.global_minimum(ctx, SEL0), [[0.5, 0.0]])


def test_social_forces_static_neighbour_paper_and_umans():
    ctx = make_ctx([[0, 0], [2, 0]], [[0, 0], [0, 0]], [[1.3, 0], [0, 0]])
    mag = 2.1 / 0.3 * math.exp(-2 / 0.3)  # b = ‖R‖ = 2 when the neighbour stands still
    f = REGISTRY["SocialForcesAvoidance"]()
    np.testing.assert_allclose(f.force(ctx, SEL0), [[-mag, 0.0]], rtol=1e-9)
    np.testing.assert_allclose(f.gradient(ctx, SEL0), [[mag, 0.0]], rtol=1e-9)
    u = REGISTRY["SocialForcesAvoidance"](umans_bugs=True)
    np.testing.assert_allclose(u.force(ctx, SEL0), [[-2 * mag, 0.0]], rtol=1e-9)  # × ‖R‖


def test_social_forces_overlap_and_obstacle():
    ctx = make_ctx([[0, 0], [0.5, 0]], [[0, 0], [0, 0]], [[1.3, 0], [0, 0]])
    np.testing.assert_allclose(REGISTRY["SocialForcesAvoidance"]().force(ctx, SEL0), [[0, 0]])
    ctx = make_ctx([0, 0], [0, 0], [1.3, 0], segs=[-1, 1, 1, 1])
    np.testing.assert_allclose(REGISTRY["SocialForcesAvoidance"]().force(ctx, SEL0),
                               [[0.0, -10 / 0.2 * math.exp(-1 / 0.2)]], rtol=1e-9)


def test_social_forces_u0_bug_option():
    from crowdkit.sim.costs.social_forces_avoidance import SocialForcesAvoidance as SF
    assert SF.from_xml({"U0": 3.0}).U0 == 3.0 and SF.from_xml({"U0": 3.0}).V0 == 2.1
    bug = SF.from_xml({"U0": 3.0}, umans_bugs=True)
    assert bug.V0 == 3.0 and bug.U0 == 10.0


def test_power_law_head_on():
    ctx = make_ctx([[0, 0], [3, 0]], [[1, 0], [-1, 0]], [[1.3, 0], [-1.3, 0]])
    # x = (-3,0), v = (2,0): a = 4, b = 6, c = 9 - 0.36, d = 1.44, τ = (6 - 1.2)/4 = 1.2
    tau = 1.2
    m = -1.5 * math.exp(-tau / 3) * (2 / tau + 1 / 3) / (4 * tau ** 2)
    np.testing.assert_allclose(REGISTRY["PowerLaw"]().force(ctx, SEL0), [[2 * m, 0.0]], rtol=1e-9)
    far = make_ctx([[0, 0], [30, 0]], [[1, 0], [-1, 0]], [[1.3, 0], [-1.3, 0]], radius=50)
    np.testing.assert_allclose(REGISTRY["PowerLaw"]().force(far, SEL0), [[0, 0]])


def test_orca_half_plane_solution_and_cost():
    ctx = make_ctx([[0, 0], [2, 0]], [[1, 0], [-1, 0]], [[1, 0], [-1, 0]], rad=0.25)
    f = REGISTRY["ORCA"]()
    # right leg d = (-0.96825, 0.25); u = (-0.125, -0.48412); point = v + u/2; v_p lies on the
    # wrong side by exactly 0.25 and projects onto the point itself
    leg = math.sqrt(4 - 0.25)
    d = np.array([-2 * leg, 2 * 0.5]) / 4
    u = (2 * d[0]) * d - np.array([2.0, 0.0])
    np.testing.assert_allclose(np.array([1.0, 0.0]) + u / 2, [0.9375, -0.2420615], atol=1e-6)
    np.testing.assert_allclose(f.global_minimum(ctx, SEL0), [[0.9375, -0.2420615]], atol=1e-6)
    c = f.cost(ctx, SEL0, cand([1, 0], [0.9375, -0.2420615]))
    np.testing.assert_allclose(c, [[0.25 + 2 * 1.6, 0.25]], atol=1e-6)
    alone = make_ctx([[0, 0], [20, 0]], [[1, 0], [0, 0]], [[3, 0], [0, 0]], radius=30)
    np.testing.assert_allclose(f.global_minimum(alone, SEL0), [[1.6, 0.0]])  # clamped to v_max


def test_orca_lines_sorted_by_distance_for_the_fallback_and_umans_overlap_arithmetic():
    from crowdkit.sim.costs.orca import _orca_lines, _sort_by_distance

    # three neighbours listed far, near, middle (CSR order); the fallback sees them nearest first
    ctx = make_ctx([[0, 0], [4, 0], [0, 1], [-2, 0]], np.zeros((4, 2)), np.zeros((4, 2)))
    lines, keys = np.empty((3, 4)), np.empty(3)
    n = _orca_lines(0, ctx.vel, ctx.rad, ctx.indptr, ctx.nbr, ctx.rel, 25.0, 5.0, 0.1, lines, keys,
                    False)
    assert n == 3
    _sort_by_distance(lines, keys, np.empty((3, 4)))
    np.testing.assert_allclose(keys, [1.0, 4.0, 16.0])
    # at rest each line is perpendicular to the neighbour direction; (d_y, −d_x) points at the
    # neighbour (the forbidden side)
    normals = np.stack([lines[:, 3], -lines[:, 2]], axis=1)
    np.testing.assert_allclose(normals, [[0, 1], [-1, 0], [1, 0]], atol=1e-12)
    # overlapping pair at rest 0.5 m apart (R = 0.6): w = −p/Δt = (−5, 0)
    ov = make_ctx([[0, 0], [0.5, 0]], np.zeros((2, 2)), np.zeros((2, 2)))
    rvo2, umans, k = np.empty((1, 4)), np.empty((1, 4)), np.empty(1)
    _orca_lines(0, ov.vel, ov.rad, ov.indptr, ov.nbr, ov.rel, 25.0, 5.0, 0.1, rvo2, k, False)
    _orca_lines(0, ov.vel, ov.rad, ov.indptr, ov.nbr, ov.rel, 25.0, 5.0, 0.1, umans, k, True)
    # RVO2: u = (R/Δt − |w|) ŵ = (6 − 5)(−1, 0), point u/2, unit direction (0, 1)
    np.testing.assert_allclose(rvo2, [[-0.5, 0.0, 0.0, 1.0]], atol=1e-12)
    # UMANS: |w|² = 25 for |w|: u = (6 − 25) w/25 = (3.8, 0), direction (0, 1/5)
    np.testing.assert_allclose(umans, [[1.9, 0.0, 0.0, 0.2]], atol=1e-12)


def _segment_distance(p, segs):
    """(n,) distance of points p (n, 2) to the nearest of segments (k, 4)."""
    a, b = segs[:, :2], segs[:, 2:]
    e = b - a
    s = np.clip(np.einsum("nkj,kj->nk", p[:, None] - a, e) / np.einsum("kj,kj->k", e, e), 0, 1)
    return np.hypot(*(p[:, None] - (a + s[..., None] * e)).transpose(2, 0, 1)).min(axis=1)


def test_orca_obstacle_lines_keep_every_allowed_velocity_off_the_obstacles():
    # RVO2's obstacle half-planes: a velocity of the speed disk left of every line moves the disk
    # for τ_O without touching a concave polygon, a clockwise square (made counterclockwise) or a
    # two-sided wall
    from crowdkit.geometry import obstacle_vertices, polygon_edges
    from crowdkit.sim.costs.orca import obstacle_lines

    polys = [np.array([[-1, -1], [1, -1], [1, 1], [-1, 1.0]]),
             np.array([[3, 0], [3, 2], [5, 2], [5, 0.0]]),
             np.array([[-4, 3], [4, 3.0]]),
             np.array([[-4, -4.5], [0, -3], [4, -4.5], [0, -2.0]])]  # concave at (0, −3)
    ov = obstacle_vertices(polys)
    assert ov.convex.sum() == len(ov) - 1
    segs = polygon_edges(polys)
    tau, r, vmax = 2.0, 0.3, 1.5
    rng = np.random.default_rng(0)
    lines, order, dist = np.empty((len(ov), 4)), np.empty(len(ov), np.int64), np.empty(len(ov))
    ts = np.linspace(0.0, tau, 41)
    allowed = 0
    for _ in range(600):
        p = rng.uniform(-6, 6, 2)
        if _segment_distance(p[None], segs)[0] < r + 0.02 or (np.abs(p) < 1).all() or \
                (3 < p[0] < 5 and 0 < p[1] < 2) or (abs(p[0]) < 4 and -4.5 < p[1] < -2):
            continue  # touching or inside (crudely: the dart's bounding box)
        v = rng.uniform(-vmax, vmax, 2)
        n = obstacle_lines(p[0], p[1], v[0], v[1], r, vmax, tau, ov.point, ov.next, ov.prev,
                           ov.unit_dir, ov.convex, lines, order, dist)
        u = rng.uniform(-vmax, vmax, (30, 2))
        u = u[np.hypot(u[:, 0], u[:, 1]) <= vmax]  # the program's speed disk (the lines' range)
        ok = np.all(lines[None, :n, 2] * (u[:, None, 1] - lines[None, :n, 1])
                    - lines[None, :n, 3] * (u[:, None, 0] - lines[None, :n, 0]) >= -1e-9, axis=1)
        for w in u[ok]:
            allowed += 1
            assert _segment_distance(p + ts[:, None] * w, segs).min() >= r - 1e-6, (p, v, w)
    assert allowed > 2000


def test_orca_max_neighbors_keeps_the_nearest_as_rvo2():
    # a person 1 m ahead walking at the agent and one 0.8 m to the left walking with it: RVO2's
    # maxNeighbors = 1 keeps only the nearest (the one beside), whose half-plane alone leaves
    # v_p free; every neighbour (0, UMANS's ORCA) or a cap above their
    # number also sees the one ahead
    pos = [[0, 0], [1.0, 0.0], [0.0, 0.8]]
    ctx = make_ctx(pos, [[1, 0], [-1, 0], [1, 0]], [[1, 0], [-1, 0], [1, 0]], rad=0.25)
    beside = make_ctx([pos[0], pos[2]], [[1, 0], [1, 0]], [[1, 0], [1, 0]], rad=0.25)
    one = REGISTRY["ORCA"](maxNeighbors=1).global_minimum(ctx, SEL0)
    np.testing.assert_array_equal(one, REGISTRY["ORCA"]().global_minimum(beside, SEL0))
    np.testing.assert_allclose(one, [[1.0, 0.0]])
    every = REGISTRY["ORCA"]().global_minimum(ctx, SEL0)
    assert np.hypot(*(every[0] - [1.0, 0.0])) > 0.1
    np.testing.assert_array_equal(REGISTRY["ORCA"](maxNeighbors=2).global_minimum(ctx, SEL0), every)
    with pytest.raises(ValueError, match="maxNeighbors"):
        REGISTRY["ORCA"](maxNeighbors=2.5)


def test_orca_obstacles_only_with_an_obstacle_horizon():
    # a wall 1 m ahead, r = 0.3: with τ_O = 2 s the agent may approach at (1 − 0.3)/2 m/s;
    # the default τ_O = 0 ignores it, as UMANS's ORCA does
    wall = [np.array([[-5.0, 1.0], [5.0, 1.0]])]
    ctx = make_ctx([0, 0], [0, 1.0], [0, 1.3], polygons=wall)
    np.testing.assert_allclose(REGISTRY["ORCA"]().global_minimum(ctx, SEL0), [[0.0, 1.3]])
    f = REGISTRY["ORCA"](timeHorizonObst=2.0)
    np.testing.assert_allclose(f.global_minimum(ctx, SEL0), [[0.0, 0.35]], atol=1e-12)
    c = f.cost(ctx, SEL0, cand([0, 0.3], [0, 0.5]))
    assert c[0, 0] == pytest.approx(1.0) and c[0, 1] > 2 * 1.6  # the second crosses the line
    # touching the wall (0.25 m < r): no velocity towards it, sliding along stays free
    touch = make_ctx([0, 0.75], [0.5, 0.2], [1.3, 1.3], polygons=wall)
    v = f.global_minimum(touch, SEL0)[0]
    assert v[1] <= 1e-12 and v[0] > 1.0


def test_rvo_cost():
    ctx = make_ctx([[0, 0], [3, 0]], [[0, 0], [0, 0]], [[1.3, 0], [0, 0]])
    c = REGISTRY["RVO"]().cost(ctx, SEL0, cand([1, 0], [0, 1], [2, 0]))
    # u = 2v - v_c = (2,0): TTC = (3 - 0.6)/2 = 1.2; (0,1) misses the neighbour
    np.testing.assert_allclose(c, [[1 / 1.2 + 0.3, math.hypot(1.3, 1), np.inf]])


def test_pledestrians_cost():
    ctx = make_ctx([[0, 0], [20, 20]], [[0, 0], [0, 0]], [[1.3, 0], [0, 0]],
                   goal=[[10, 0], [20, 20]])
    c = REGISTRY["PLEdestrians"]().cost(ctx, SEL0, cand([1, 0]))
    assert c[0, 0] == pytest.approx(3 * (2.23 + 1.26) + 2 * math.sqrt(2.23 * 1.26) * 7)
    near = make_ctx([[0, 0], [1, 0]], [[0, 0], [0, 0]], [[1.3, 0], [0, 0]])
    # TTC 0.4 < 0.5
    assert np.isinf(REGISTRY["PLEdestrians"]().cost(near, SEL0, cand([1, 0]))[0, 0])


def test_karamouzas_cost_and_angle_rule():
    ctx = make_ctx([0, 0], [1.3, 0], [1.3, 0])
    f = REGISTRY["Karamouzas"]()
    c = f.cost(ctx, SEL0, cand([1.3, 0], [1.3 * math.cos(0.1), 1.3 * math.sin(0.1)], [0.5, 0]))
    # no collision: only ±0.05 rad, v_pref ± 0.05
    np.testing.assert_allclose(c, [[5 * 0.5, np.inf, np.inf]])
    assert max_deviation_angle(7.0, 8.0, False) == pytest.approx(D_MIN + (D_MID - D_MIN) / 2)
    assert max_deviation_angle(7.0, 8.0, True) == pytest.approx(D_MIN + D_MID - 0.5)


def test_karamouzas_zero_candidate_pays_alpha():
    # a neighbour 1.5 m ahead at rest: TTC(v_p) = 0.9/1.3 < tc_min, every speed admissible
    ctx = make_ctx([[0, 0], [1.5, 0]], [[0, 0], [0, 0]], [[1.3, 0], [0, 0]])
    c = REGISTRY["Karamouzas"]().cost(ctx, SEL0, cand([0, 0]))
    # α(1 − 0/2) + β·0 + γ·1.3/3.2 + δ·0 (TTC(0) = ∞)
    assert c[0, 0] == pytest.approx(5.0 + 1.3 / 3.2)


def test_moussaid_cost():
    ctx = make_ctx([0, 0], [0, 0], [1.3, 0], tau=0.5)
    c = REGISTRY["Moussaid"]().cost(ctx, SEL0, cand([1.3, 0], [0.65, 0], [0, 1.3]))
    np.testing.assert_allclose(c, [[1.0, 1.25, 129.0]])  # K = 1 along v_p, 2·64 + 1 sideways


def test_ttca_dca_cost_and_gradient():
    ctx = make_ctx([[0, 0], [2, 0]], [[1, 0], [0, 0]], [[1.3, 0], [0, 0]])
    c = REGISTRY["TtcaDca"]().cost(ctx, SEL0, cand([1, 0]))
    cm = 1 - (1 + math.exp(-0.5 * (0.3 / 2) ** 2)) / 2
    assert c[0, 0] == pytest.approx(math.exp(-0.5 * 1.4 ** 2) + cm)  # ttca 1.4, dca 0
    alone = make_ctx([0, 0], [1, 0], [1.3, 0])
    g = REGISTRY["TtcaDca"]().gradient(alone, SEL0)
    def cmf(s):
        return 1 - (1 + math.exp(-0.5 * ((s - 1.3) / 2) ** 2)) / 2

    assert g[0, 0] == pytest.approx((cmf(1.1) - cmf(0.9)) / 0.2)
    assert g[0, 1] == pytest.approx(0.0, abs=1e-12)


def test_foe_cost():
    ctx = make_ctx([[0, 0], [4, 0]], [[1, 0], [0, 0]], [[1.3, 0], [0, 0]])
    c = REGISTRY["FOEAvoidance"]().cost(ctx, SEL0, cand([1, 0], [0, 0]))
    np.testing.assert_allclose(c, [[2.0, 0.0]])  # ttc 4 → I = 10 − 8; focus on the neighbour


def test_vantoll_and_paris_alone():
    ctx = make_ctx([0, 0], [1.3, 0], [1.3, 0])
    np.testing.assert_allclose(REGISTRY["VanToll"]().cost(ctx, SEL0, cand([1.3, 0], [0.65, 0])),
                               [[0.0, 0.5]], atol=1e-12)
    np.testing.assert_allclose(REGISTRY["Paris"]().cost(ctx, SEL0, cand([1.3, 0], [0, 1.3])),
                               [[0.0, 250 + 0.001 * 1.3 * math.sqrt(2)]], atol=1e-9)


def test_random_function_is_seeded():
    a = REGISTRY["RandomFunction"]().cost(make_ctx([0, 0], [0, 0], [1, 0], seed=3), SEL0,
                                          cand(*[[0, 0]] * 5))
    b = REGISTRY["RandomFunction"]().cost(make_ctx([0, 0], [0, 0], [1, 0], seed=3), SEL0,
                                          cand(*[[0, 0]] * 5))
    np.testing.assert_array_equal(a, b)
    assert np.all(np.abs(a) <= 1) and np.unique(a).size == 5


def test_ttca_dca_umans_polar_gradient_turns_towards_the_goal():
    # alone, v = (1, 0), v_p = (0, 1.3): α = +π/2 (v_p counterclockwise of v), Δs = −0.3
    ctx = make_ctx([0, 0], [1, 0], [0, 1.3])
    f = REGISTRY["TtcaDca"](umans_bugs=True)
    g_th = (math.pi / 2) / 8 * math.exp(-0.5 * (math.pi / 4) ** 2)
    g_s = -0.3 / 8 * math.exp(-0.5 * 0.15 ** 2)
    a, b = math.sin(g_th), 1 - math.cos(g_th) + g_s
    np.testing.assert_allclose(f.gradient(ctx, SEL0), [[b, -a]], rtol=1e-12)
    # exactly opposite (the head-on ridge): α = +π, a counterclockwise turn, as UMANS's signed angle
    back = make_ctx([0, 0], [-1, 0], [1.3, 0])
    assert f.gradient(back, SEL0)[0, 1] > 0  # −∇ points to −y: v = (−1, 0) turns counterclockwise
    d = REGISTRY["TtcaDca"]().gradient(back, SEL0)
    assert d[0, 1] > 0  # the default's ridge rule turns the same way


def test_foe_umans_polar_gradient_one_neighbour():
    # v = (1, 0); a neighbour 3 m ahead, 0.2 m to the left (frame: lateral = right-hand, forward)
    ctx = make_ctx([[0, 0], [3, 0.2]], [[1, 0], [-1, 0]], [[1.3, 0], [-1.3, 0]])
    p_lat, p_fwd, u_lat, u_fwd = -0.2, 3.0, 0.0, -2.0
    xf, xg = u_lat / u_fwd, p_lat / p_fwd
    sigma = (0.6 / p_fwd) / math.log(10)
    ttc = -p_fwd / u_fwd  # 1.5 s: importance 10 − 3 = 7
    e = 7.0 * math.exp(-abs(xg - xf) / sigma) * np.sign(xg - xf) / sigma
    g_th = float(np.clip(e * (xf ** 2 - xg ** 2 - 1.0 / -u_fwd), -0.1, 0.1))
    g_s = e * (-xf / -u_fwd)
    a, b = math.sin(g_th), 1 - math.cos(g_th) + g_s
    expect = [[-(a * 0 + b * 1), -(a * -1 + b * 0)]]  # −R(a, b), R = [(d_y, −d_x), d], d = (1, 0)
    got = REGISTRY["FOEAvoidance"](umans_bugs=True).gradient(ctx, SEL0)
    np.testing.assert_allclose(got, expect, rtol=1e-12)
    assert ttc == 1.5 and g_th == 0.1  # clamped


def test_orca_fallback_sort_is_a_stable_sort_by_distance():
    """The bucket sort of the fallback orders rows as a stable sort of the keys does, ties (a
    lattice's equal distances) in their given order, for short and long lists."""
    from crowdkit.sim.costs.orca import _sort_by_distance

    rng = np.random.default_rng(0)
    for n in (1, 5, 33, 150, 400):
        keys = rng.choice(rng.uniform(0, 25, max(n // 3, 1)), n)  # every key about 3 times
        keys[: n // 10] = 0.0
        lines = rng.normal(size=(n, 4))
        order = np.argsort(keys, kind="stable")
        got_l, got_k = lines.copy(), keys.copy()
        _sort_by_distance(got_l, got_k, np.empty((n, 4)))
        np.testing.assert_array_equal(got_k, keys[order])
        np.testing.assert_array_equal(got_l, lines[order])
