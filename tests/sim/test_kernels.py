"""The fast kernel paths give exactly the values of the plain ones they replace."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from crowdkit import schema as S
from crowdkit.sim import load_scenario
from crowdkit.sim._geometry import (
    angle_below,
    angle_between,
    collides_before,
    ttc_fast,
    ttc_first,
    ttc_prepare,
)
from crowdkit.sim.costs._kernels import angle_below_norms
from crowdkit.sim.neighbours import neighbour_csr

SCEN = Path(__file__).resolve().parents[2] / "crowdkit" / "sim" / "scenarios"


def test_angle_below_equals_acos_comparison():
    rng = np.random.default_rng(0)
    v = rng.normal(size=(4000, 4))
    v[:50, :2] = 0.0  # zero vectors: angle 0
    v[50:100, 2:] = v[50:100, :2] * 3.0  # parallel: angle 0 (or rounding noise)
    for limit in (math.pi / 2, 100 * math.pi / 180, 0.05, np.nextafter(math.pi / 2, 4.0), -0.2,
                  4.0):
        for a in v:
            want = angle_between(a[0], a[1], a[2], a[3]) < limit
            assert angle_below(a[0], a[1], a[2], a[3], limit, math.cos(limit)) == want
    # exactly at the boundary the acos path decides: perpendicular vectors have angle π/2
    assert not angle_below(1.0, 0.0, 0.0, 1.0, math.pi / 2, math.cos(math.pi / 2))


def test_angle_below_with_known_norms_is_angle_below():
    rng = np.random.default_rng(5)
    v = rng.normal(size=(3000, 4))
    v[:30, :2] = 0.0
    for limit in (np.nextafter(math.pi / 2, 4.0), 100 * math.pi / 180, 0.05, -0.2, 4.0):
        c = math.cos(limit)
        w = v.copy()  # b at angles whose cosine is within a few 1e−9 of cos(limit)
        phi = np.arctan2(w[:, 1], w[:, 0]) + math.acos(max(min(c, 1.0), -1.0)) \
            + rng.uniform(-5e-9, 5e-9, len(w))
        w[1000:2000, 2] = np.cos(phi[1000:2000]) * 2.0
        w[1000:2000, 3] = np.sin(phi[1000:2000]) * 2.0
        for a in w:
            na = math.sqrt(a[0] * a[0] + a[1] * a[1])
            nb = math.sqrt(a[2] * a[2] + a[3] * a[3])
            assert angle_below_norms(a[0], a[1], na, a[2], a[3], nb, limit, c) == \
                angle_below(a[0], a[1], a[2], a[3], limit, c)


def test_prepared_ttc_matches_ttc_first():
    rng = np.random.default_rng(1)
    pos = rng.uniform(-3, 3, size=(40, 2))
    vel = rng.uniform(-1.5, 1.5, size=(40, 2))
    rad = np.full(40, 0.3)
    pos[1] = pos[0] + [0.5, 0.0]  # agents 0 and 1 touch
    segs = np.array([[-4.0, 2.0, 4.0, 2.0]])
    indptr, nbr, rel = neighbour_csr(pos, 5.0)
    for i in range(40):
        for ignore in (True, False):
            prep = np.empty((indptr[i + 1] - indptr[i], 6))
            cnt, touching, vnb = ttc_prepare(i, rad, vel, indptr, nbr, rel, 16.0, ignore, prep)
            assert np.all(np.diff(prep[:cnt, 5]) >= 0)  # sorted by gap
            for u in rng.uniform(-2, 2, size=(30, 2)):
                want = ttc_first(i, u[0], u[1], pos[i, 0], pos[i, 1], rad, vel, indptr, nbr, rel,
                                 segs, 16.0, ignore)
                got = ttc_fast(i, u[0], u[1], pos[i, 0], pos[i, 1], rad, prep, cnt, touching, segs,
                               16.0, ignore, vnb)
                assert got == want
                assert collides_before(i, u[0], u[1], pos[i, 0], pos[i, 1], rad, prep, cnt,
                                       touching, segs, 16.0, ignore, 0.5, vnb) == (want < 0.5)


def test_two_threads_give_the_same_trajectories():
    # also the serial step's fused ORCA policy and move kernels against the general path
    cols = [S.X, S.Y, S.VX, S.VY]
    # few steps: on a busy 2-core machine the parallel kernels are slow (see crowdkit.sim._jit)
    for name in ("Circle25-ORCA.xml", "Circle10-Dutra.xml", "Corridor-PLEdestrians.xml"):
        a = load_scenario(SCEN / name, threads=1).run(n_steps=25).trajectories[cols].to_numpy()
        b = load_scenario(SCEN / name, threads=2).run(n_steps=25).trajectories[cols].to_numpy()
        np.testing.assert_array_equal(a, b)


def _fused_equals_general(sim):
    """Policy.new_velocity on the next step's context gives bit for bit the general path's
    velocities (symmetry kick, acceleration, clamps one after the other), from the same draws."""
    from crowdkit.sim.policy import _new_velocity

    ctx, sel = _next_context(sim)
    pol = sim.policies[0]
    assert sel.size > 20
    state = sim.rng.bit_generator.state
    ctx.rng = np.random.default_rng()
    ctx.rng.bit_generator.state = state
    fused = pol.new_velocity(ctx, sel)
    ctx.rng.bit_generator.state = state
    kick = pol.symmetry_kick(ctx, sel)
    assert kick is not None and np.abs(kick).max() > 0
    general = _new_velocity(np.ascontiguousarray(pol.acceleration(ctx, sel, kick)), ctx.vel,
                            ctx.vpref, ctx.max_acc, ctx.max_speed, sel, ctx.dt)
    np.testing.assert_array_equal(fused, general)


def test_fused_orca_policy_equals_the_general_path():
    """The one-call ORCA path (serial), with walls (τ_O > 0) and with maxNeighbors."""
    from crowdkit.challenge.scenarios import EpisodeSpec, build_scenario
    from crowdkit.sim import Simulation

    for k in (0, 10):
        spec = EpisodeSpec(layout="s_corridor", flow="crossing", density_ppm2=1.5,
                           crowd_max_neighbors=k)
        sim = Simulation(build_scenario(spec).crowd, seed=3)
        for _ in range(60):
            sim.step()
        assert sim.policies[0]._orca is not None and sim.policies[0]._orca.timeHorizonObst > 0
        _fused_equals_general(sim)


def test_compiled_policy_tails_equal_the_general_path():
    """Gradient policies of one and two costs, and sampling with random candidates."""
    for name in ("Circle25-PowerLaw.xml", "Circle25-Dutra.xml", "Circle25-RVO.xml"):
        sim = load_scenario(SCEN / name, seed=2)
        for _ in range(20):
            sim.step()
        _fused_equals_general(sim)


def _next_context(sim):
    """(context, agents) that the next step hands to the first policy (the step is taken)."""
    pol = sim.policies[0]
    captured = {}

    def capture(ctx, sel, _orig=pol.new_velocity):
        captured["ctx"], captured["sel"] = ctx, sel
        return _orig(ctx, sel)

    object.__setattr__(pol, "new_velocity", capture)
    sim.step()
    object.__delattr__(pol, "new_velocity")
    return captured["ctx"], captured["sel"]


def _ttca_dca_cost(ctx, i, v, f):
    """TtcaDca's C(v) for agent i written from the formula (module
    docstring), one pair at a time."""
    from crowdkit.sim.costs.ttca_dca import COS_VIEW_HALF_UP, VIEW_HALF_UP

    num = den = 0.0
    vi = ctx.vel[i]
    for k in range(ctx.indptr[i], ctx.indptr[i + 1]):
        c = ctx.rel[k]
        if c @ c >= f.range ** 2 or not angle_below(c[0], c[1], vi[0], vi[1], VIEW_HALF_UP,
                                                    COS_VIEW_HALF_UP):
            continue
        j = ctx.nbr[k]
        dm = math.sqrt(c[0] * c[0] + c[1] * c[1])
        gap = dm - ctx.rad[i] - ctx.rad[j]
        px, py = c[0] / dm * gap, c[1] / dm * gap
        g = gap if abs(gap) > 1e-6 else 1e-6
        ux, uy = ctx.vel[j, 0] - v[0], ctx.vel[j, 1] - v[1]
        u2 = ux * ux + uy * uy
        ttca = max(0.0, -(px * ux + py * uy) / u2) if u2 else 0.0
        dca = math.sqrt((px + ux * ttca) ** 2 + (py + uy * ttca) ** 2)
        num += 1.0 / (g * g) * math.exp(-0.5 * ((ttca / f.sigmaTtca) ** 2
                                                + (dca / f.sigmaDca) ** 2))
        den += 1.0 / (g * g)
    alpha = angle_between(v[0], v[1], ctx.vpref[i, 0], ctx.vpref[i, 1])
    ds = math.sqrt(v[0] * v[0] + v[1] * v[1]) - ctx.pref_speed[i]
    cm = 1.0 - (math.exp(-0.5 * (alpha / f.sigmaAngle_goal) ** 2)
                + math.exp(-0.5 * (ds / f.sigmaSpeed_goal) ** 2)) / 2.0
    return cm + (num / den if den > 0.0 else 0.0)


def test_ttca_dca_kernels_equal_the_formula_and_the_ridge_rule():
    """The compiled cost is the pairwise formula bit for bit, and the compiled gradient is its
    central difference plus the ridge rule (TtcaDca docstring) in NumPy, on a crowded state with
    a few agents walking exactly away from their goals (the ridge α = π)."""
    from crowdkit.sim.costs import REGISTRY
    from crowdkit.sim.costs._base import FD_DELTA, CostFunction

    sim = load_scenario(SCEN / "Circle25-Dutra.xml")
    for _ in range(30):
        sim.step()
    ctx, sel = _next_context(sim)
    ctx.vel[:4] = -0.7 * ctx.vpref[:4]
    f = REGISTRY["TtcaDca"]()
    cand = ctx.vel[sel][:, None, :] + np.array([[0.0, 0.0], [0.3, -0.2], [-1.0, 0.4]])
    got = f.cost(ctx, sel, cand)
    want = [[_ttca_dca_cost(ctx, i, v, f) for v in cand[ii]] for ii, i in enumerate(sel)]
    np.testing.assert_array_equal(got, want)

    g = CostFunction.gradient(f, ctx, sel)  # central difference of the cost
    v, vp = ctx.vel[sel], ctx.vpref[sel]
    nv = np.linalg.norm(v, axis=1)
    cross = v[:, 0] * vp[:, 1] - v[:, 1] * vp[:, 0]
    dot = np.einsum("nk,nk->n", v, vp)
    ridge = np.flatnonzero((nv > 0) & (dot < 0) & (np.abs(cross) <= 1e-12 * nv * np.abs(dot)))
    assert set(ridge) >= {0, 1, 2, 3}
    n = np.stack([-v[ridge, 1], v[ridge, 0]], axis=1) / nv[ridge, None]
    c = f.cost(ctx, sel[ridge], np.stack([v[ridge], v[ridge] + FD_DELTA * n], axis=1))
    g[ridge] += ((c[:, 1] - c[:, 0]) / FD_DELTA - np.einsum("nk,nk->n", g[ridge], n))[:, None] * n
    np.testing.assert_array_equal(f.gradient(ctx, sel), g)


def _social_force(ctx, i, f):
    """SocialForcesAvoidance's force on agent i written from its docstring, one pair at a time."""
    from crowdkit.geometry import nearest_on_segment

    fx = fy = 0.0
    for k in range(ctx.indptr[i], ctx.indptr[i + 1]):
        rx, ry = -ctx.rel[k, 0], -ctx.rel[k, 1]
        j = ctx.nbr[k]
        m1 = math.sqrt(rx * rx + ry * ry)
        if m1 * m1 > f.range ** 2 or m1 <= ctx.rad[i] + ctx.rad[j]:
            continue
        vb = math.sqrt(ctx.vel[j, 0] ** 2 + ctx.vel[j, 1] ** 2)
        pn = math.sqrt(ctx.vpref[j, 0] ** 2 + ctx.vpref[j, 1] ** 2)
        ex, ey = (ctx.vpref[j, 0] / pn, ctx.vpref[j, 1] / pn) if pn > 0 else (0.0, 0.0)
        yx, yy = vb * f.dt * ex, vb * f.dt * ey
        m2 = math.sqrt((rx - yx) ** 2 + (ry - yy) ** 2)
        bsq = (m1 + m2) ** 2 - (vb * f.dt) ** 2
        if bsq <= 0 or m2 <= 1e-12 or 0.5 * math.sqrt(bsq) < 0.001:
            continue
        b = 0.5 * math.sqrt(bsq)
        dvdb = f.V0 / f.sigma * math.exp(-b / f.sigma)
        if f.umans_bugs:
            ym = math.sqrt(yx * yx + yy * yy)
            cosry = (rx * yx + ry * yy) / (m1 * ym) if ym > 0 else 0.0
            db = 2.0 * (m1 + m2) * (1.0 + (2.0 * m1 - 2.0 * ym * cosry) / (2.0 * m2)) / (8.0 * b)
            gx, gy = rx * dvdb * db, ry * dvdb * db
        else:
            s = dvdb * (m1 + m2) / (4.0 * b)
            gx, gy = s * (rx / m1 + (rx - yx) / m2), s * (ry / m1 + (ry - yy) / m2)
        half = 100 * math.pi / 180
        scale = (1.0 if angle_below(ctx.vel[i, 0], ctx.vel[i, 1], -rx, -ry, half, math.cos(half))
                 else 0.5)
        fx += scale * gx
        fy += scale * gy
    for a in ctx.segs:
        cx, cy = nearest_on_segment(ctx.pos[i, 0], ctx.pos[i, 1], *a)
        dx, dy = ctx.pos[i, 0] - cx, ctx.pos[i, 1] - cy
        d = math.sqrt(dx * dx + dy * dy)
        if d < 0.001 or d * d > f.range ** 2:
            continue
        mag = f.U0 / f.R * math.exp(-d / f.R)
        fx, fy = ((fx + dx * mag, fy + dy * mag) if f.umans_bugs
                  else (fx + dx / d * mag, fy + dy / d * mag))
    return fx, fy


def test_social_forces_kernel_equals_the_formula():
    """The compiled force (vector loops, view test without division) is the pairwise formula
    bit for bit, in both modes, in a crowded corridor with walls."""
    for bugs in (False, True):
        sim = load_scenario(SCEN / "Corridor-SocialForces.xml", umans_bugs=bugs)
        for _ in range(40):
            sim.step()
        ctx, sel = _next_context(sim)
        f = sim.policies[0].costs[0]
        assert type(f).__name__ == "SocialForcesAvoidance" and ctx.segs.size
        want = [_social_force(ctx, i, f) for i in sel]
        np.testing.assert_array_equal(f.force(ctx, sel), want)


def test_sampling_candidates_and_choice_equal_the_numpy_formulas():
    """Regular (Karamouzas's grid) and random candidates, and the least-cost choice with ties,
    forbidden candidates and NaN, are the NumPy expressions they replace, bit for bit."""
    from crowdkit.sim.policy import SamplingParameters, _best_candidate

    sim = load_scenario(SCEN / "Circle25-Karamouzas.xml")
    for _ in range(15):
        sim.step()
    ctx, sel = _next_context(sim)
    rand = SamplingParameters(type="random", random_samples=40, base_direction="unit",
                              radius="maximum acceleration")
    for params in (sim.policies[0].sampling, rand):
        state = ctx.rng.bit_generator.state
        got = params.candidates(ctx, sel)
        ctx.rng.bit_generator.state = state
        d = np.tile([1.0, 0.0], (len(sel), 1))
        if params.base_direction == "preferred velocity":  # every agent is still on its way
            d = ctx.vpref[sel] / np.linalg.norm(ctx.vpref[sel], axis=1)[:, None]
        theta0 = np.arctan2(d[:, 1], d[:, 0])
        if params.type == "random":
            half = params.angle_deg / 360.0 * np.pi
            ang = ctx.rng.uniform(-half, half, size=(len(sel), 40))
            length = ctx.rng.uniform(0.0, 1.0, size=(len(sel), 40)) * np.minimum(
                2 * ctx.max_speed[sel], ctx.max_acc[sel] * ctx.dt)[:, None]
        else:
            grid = params.regular_grid()
            ang = np.broadcast_to(grid[:, 1], (len(sel), len(grid)))
            length = grid[None, :, 0] * ctx.max_speed[sel][:, None]
        th = theta0[:, None] + ang
        cos, sin = np.vectorize(math.cos)(th), np.vectorize(math.sin)(th)  # libm's, as numba's
        want = 0.0 + np.stack([length * cos, length * sin], axis=2)  # base 0
        np.testing.assert_array_equal(got, want)
    rng = np.random.default_rng(0)
    cand = rng.normal(size=(6, 5, 2))
    cost = rng.normal(size=(6, 5))
    cost[1, 2:] = cost[1, 1]  # ties: the first
    cost[2] = np.inf  # nothing allowed: v* = 0
    cost[3, 3] = np.nan  # a NaN counts as least (np.argmin), and is not finite: v* = 0
    other = rng.normal(size=(6, 5))
    total = 0.0 + 2.0 * cost + 0.5 * other
    best = np.argmin(total, axis=1)
    want = cand[np.arange(6), best]
    want[~np.isfinite(total[np.arange(6), best])] = 0.0
    np.testing.assert_array_equal(_best_candidate(cand, (cost, other), np.array([2.0, 0.5])), want)


def test_rvo_least_cost_candidate_is_the_sampling_choice():
    """RVO's bound-pruned minimum is _best_candidate of its costs, bit for bit: in a crowd and by
    walls, with ties, candidates beyond v_max, w = 0 and other coefficients; none for a NaN
    candidate or a coefficient of 0 (the policy then costs every candidate)."""
    import dataclasses

    from crowdkit.sim.policy import _best_candidate

    for name, steps in (("Circle25-RVO.xml", 40), ("Corridor-RVO.xml", 20)):
        sim = load_scenario(SCEN / name)
        for _ in range(steps):
            sim.step()
        ctx, sel = _next_context(sim)
        cand = sim.policies[0].sampling.candidates(ctx, sel)
        cand[:, 1::7] = cand[:, 0:1]  # ties with the first candidate
        cand[:5, 3] = 10.0  # beyond v_max
        cand[5:12] = 10.0  # every candidate beyond v_max: v* = 0
        f = sim.policies[0].costs[0]
        assert name.startswith("Corridor") == bool(ctx.segs.size)
        for g, coeff in ((f, 1.0), (f, 2.5), (dataclasses.replace(f, w=0.0), 1.0)):
            got = g.least_cost_candidate(ctx, sel, cand, coeff)
            want = _best_candidate(cand, (g.cost(ctx, sel, cand),), np.array([coeff]))
            np.testing.assert_array_equal(got, want)
        assert np.all(got[5:12] == 0.0) and np.any(got[12:] != 0.0)
        assert f.least_cost_candidate(ctx, sel, cand, 0.0) is None
        cand[12, 4] = np.nan
        assert f.least_cost_candidate(ctx, sel, cand, 1.0) is None
