"""The fast kernel paths give exactly the values of the plain ones they replace."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from crowdkit import schema as S
from crowdkit.sim import load_scenario
from crowdkit.sim._geometry import (angle_below, angle_between, collides_before, ttc_fast, ttc_first,
                                    ttc_prepare)
from crowdkit.sim.neighbours import neighbour_csr

SCEN = Path(__file__).resolve().parents[2] / "crowdkit" / "sim" / "scenarios"


def test_angle_below_equals_acos_comparison():
    rng = np.random.default_rng(0)
    v = rng.normal(size=(4000, 4))
    v[:50, :2] = 0.0  # zero vectors: angle 0
    v[50:100, 2:] = v[50:100, :2] * 3.0  # parallel: angle 0 (or rounding noise)
    for limit in (math.pi / 2, 100 * math.pi / 180, 0.05, np.nextafter(math.pi / 2, 4.0), -0.2, 4.0):
        for a in v:
            want = angle_between(a[0], a[1], a[2], a[3]) < limit
            assert angle_below(a[0], a[1], a[2], a[3], limit, math.cos(limit)) == want
    # exactly at the boundary the acos path decides: perpendicular vectors have angle π/2
    assert not angle_below(1.0, 0.0, 0.0, 1.0, math.pi / 2, math.cos(math.pi / 2))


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


def test_fused_orca_policy_equals_the_general_path():
    """Policy.new_velocity's one-call ORCA path (serial) gives bit for bit the general path's
    velocities (v*, symmetry kick, a*, clamps), with walls (τ_O > 0) and with maxNeighbors."""
    from crowdkit.challenge.scenarios import EpisodeSpec, build_scenario
    from crowdkit.sim import Simulation
    from crowdkit.sim.policy import _new_velocity

    for k in (0, 10):
        spec = EpisodeSpec(layout="s_corridor", flow="crossing", density_ppm2=1.5,
                           crowd_max_neighbors=k)
        sim = Simulation(build_scenario(spec).crowd, seed=3)
        for _ in range(60):
            sim.step()
        pol = sim.policies[0]
        assert pol._orca is not None and pol._orca.timeHorizonObst > 0
        captured = {}

        def capture(ctx, sel, _orig=pol.new_velocity):
            captured["ctx"], captured["sel"] = ctx, sel
            return _orig(ctx, sel)

        object.__setattr__(pol, "new_velocity", capture)  # the next step's context
        sim.step()
        object.__delattr__(pol, "new_velocity")
        ctx, sel = captured["ctx"], captured["sel"]
        assert sel.size > 50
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
