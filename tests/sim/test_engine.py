"""Behaviour of the engine on our scenario files: UMANS's head-on standstill, circles, toric wrap."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from crowdkit import schema as S
from crowdkit.sim import load_scenario, load_scenario_spec, Simulation
from crowdkit.sim.neighbours import neighbour_csr
from crowdkit.sim.output import write_umans_csv

SCEN = Path(__file__).resolve().parents[2] / "crowdkit" / "sim" / "scenarios"


def test_head_on_social_forces_standstill_like_umans():
    res = load_scenario(SCEN / "1to1-180Degrees-SocialForces.xml").run()
    df = res.trajectories
    a0 = df[df[S.AGENT_ID] == 0]
    # UMANS's measured first rows: 0.1,-4.974,0 and 0.2,-4.9272,0
    np.testing.assert_allclose(a0[[S.T, S.X, S.Y]].to_numpy()[:2], [[0.1, -4.974, 0], [0.2, -4.9272, 0]],
                               atol=1e-9)
    last = df.groupby(S.AGENT_ID).tail(1)
    assert np.all((np.abs(last[S.X]) > 0.25) & (np.abs(last[S.X]) < 0.30))
    np.testing.assert_allclose(last[S.Y], 0.0)
    assert np.all(np.abs(last[S.VX]) < 1e-6)
    assert res.metrics["reached_goal"] == 0


def test_csv_rows_equal_end_time_over_dt(tmp_path):
    sim = load_scenario(SCEN / "1to1-90Degrees-RVO.xml")
    res = sim.run()
    files = write_umans_csv(res.trajectories, out_dir=tmp_path)
    assert sorted(f.name for f in files) == ["output_0.csv", "output_1.csv"]
    for f in files:
        rows = np.loadtxt(f, delimiter=",")
        assert rows.shape == (200, 3)  # end_time 20 s / Δt 0.1 s
        np.testing.assert_allclose(rows[:3, 0], [0.1, 0.2, 0.3])
    S.validate_trajectories(res.trajectories)
    assert res.trajectories.attrs["dt_s"] == 0.1


@pytest.mark.parametrize("policy, max_events, max_overlap", [
    ("ORCA", 0, 0.01), ("RVO", 0, 0.01), ("Moussaid", 0, 0.01),
    ("PowerLaw", 5, 0.10), ("SocialForces", 600, 0.16), ("Dutra", 5, 0.22),
    ("PLEdestrians", 400, 0.11),
])
def test_circle10_policies_reach_goals(policy, max_events, max_overlap):
    spec = load_scenario_spec(SCEN / f"Circle10-{policy}.xml")
    sc = dataclasses.replace(spec, end_time_s=40.0)
    m = Simulation(sc).run().metrics
    assert m["reached_goal"] == 10
    assert m["overlap_events"] <= max_events
    assert m["max_overlap_m"] <= max_overlap


@pytest.mark.parametrize("n", [10, 25, 50])
def test_orca_circles_reach_goals_within_umans_end_time(n):
    # UMANS's policy (range 5 m, τ 5 s, global), the shipped file run to its (UMANS's) 100 s
    spec = load_scenario_spec(SCEN / f"Circle{n}-ORCA.xml")
    assert spec.end_time_s == 100.0
    sim = Simulation(spec)
    m = sim.run().metrics
    assert m["reached_goal"] == n
    assert np.nanmax(sim.reach_time) < 60.0
    # the infeasible-case LP only minimises the largest violation, then a_max clips the result:
    # the dense centre of the larger circles overlaps by several cm (RVO2 too, ≈ 7 cm)
    assert m["max_overlap_m"] < (0.01 if n == 10 else 0.25)


def test_orca_without_perturbation_keeps_the_circle10_ring():
    # RVO2's arithmetic alone (ε = 0): the ten agents close into a ring around the centre and
    # stay there, which is why the default adds the symmetry-breaking draw
    spec = load_scenario_spec(SCEN / "Circle10-ORCA.xml")
    pol = spec.policies[0]
    pol = dataclasses.replace(pol, costs=(dataclasses.replace(pol.costs[0], perturbation=0.0),))
    sim = Simulation(dataclasses.replace(spec, policies={0: pol}, end_time_s=60.0))
    m = sim.run().metrics
    assert m["reached_goal"] == 0
    r = np.linalg.norm(sim.pos, axis=1)
    assert np.all((r > 0.9) & (r < 1.05)) and np.abs(sim.vel).max() < 1e-3


@pytest.mark.parametrize("n", [10, 25, 50])
def test_orca_circles_reach_goals_without_overlap_with_options(n):
    # the documented options: ORCA with a 2 m range, and the engine's non-penetration step
    m = load_scenario(SCEN / f"Circle{n}-ORCA-ShortRange.xml", prevent_overlaps=True).run().metrics
    assert m["reached_goal"] == n
    assert m["max_overlap_m"] <= 0.01 and m["overlap_events"] == 0


def test_prevent_overlaps_projection_head_on():
    from crowdkit.sim.simulation import _project_overlap_free

    # gap 0.1 m, closing at 2 m/s > gap/Δt = 1 m/s: each loses 0.5 m/s along the centre line,
    # the tangential 0.3 m/s of agent 0 is kept
    vel = np.array([[1.0, 0.3], [-1.0, 0.0]])
    indptr, nbr, rel = neighbour_csr(np.array([[0.0, 0.0], [0.7, 0.0]]), 2.0)
    _project_overlap_free(vel, np.array([0.3, 0.3]), indptr, nbr, rel, 0.1, 10)
    np.testing.assert_allclose(vel, [[0.5, 0.3], [-0.5, 0.0]])
    sim = load_scenario(SCEN / "1to1-180Degrees-SocialForces.xml", prevent_overlaps=True)
    assert sim.run(n_steps=50).metrics["max_overlap_m"] == 0.0


def test_karamouzas_circle25_reaches_goals():
    m = load_scenario(SCEN / "Circle25-Karamouzas.xml").run().metrics
    assert m["reached_goal"] == 25  # the zero candidate no longer looks aligned with v_p


def test_orca_crossing_flows_without_overlap():
    m = load_scenario(SCEN / "25to25-90Degrees-ORCA.xml").run().metrics
    assert m["reached_goal"] == 50
    assert m["max_overlap_m"] <= 0.01


def test_toric_wrap_around():
    sim = load_scenario(SCEN / "Toric-ORCA.xml")
    df = sim.run(n_steps=150).trajectories
    assert df[S.X].between(-5, 5).all() and df[S.Y].between(-5, 5).all()
    jumps = df.groupby(S.AGENT_ID)[S.X].diff().abs()
    assert (jumps > 5).sum() >= 20  # every agent crossed the x border at least once


def test_same_seed_same_trajectories():
    a = load_scenario(SCEN / "Circle10-RVO.xml", seed=7).run(n_steps=60).trajectories
    b = load_scenario(SCEN / "Circle10-RVO.xml", seed=7).run(n_steps=60).trajectories
    c = load_scenario(SCEN / "Circle10-RVO.xml", seed=8).run(n_steps=60).trajectories
    np.testing.assert_array_equal(a[[S.X, S.Y]].to_numpy(), b[[S.X, S.Y]].to_numpy())
    assert not np.array_equal(a[[S.X, S.Y]].to_numpy(), c[[S.X, S.Y]].to_numpy())


def test_corridor_walls_hold_agents():
    df = load_scenario(SCEN / "Corridor-SocialForces.xml").run(n_steps=200).trajectories
    assert df[S.Y].abs().max() < 3.0


def test_orca_with_obstacle_horizon_stops_short_of_a_wall(tmp_path):
    # one ORCA agent whose goal lies behind a wall: with timeHorizonObst (RVO2) it stops short of
    # the wall; UMANS's ORCA (no attribute) walks into it and only contact forces hold it
    def run(attr):
        f = tmp_path / f"wall{len(attr)}.xml"
        f.write_text(f"""<Simulation delta_time="0.1" end_time="6"><World type="Infinite">
<Obstacles><Obstacle><Point x="-5" y="2"/><Point x="5" y="2"/></Obstacle></Obstacles></World>
<Policies><Policy id="0" OptimizationMethod="global"><costfunction name="ORCA" {attr}/></Policy>
</Policies><Agents><Agent rad="0.3" pref_speed="1.3" max_speed="1.6"><pos x="0" y="0"/>
<goal x="0" y="4"/><Policy id="0"/></Agent></Agents></Simulation>""")
        return load_scenario(f).run().trajectories[S.Y].max()
    assert 1.6 < run('timeHorizonObst="2"') <= 1.7 + 1e-9
    assert run("") > 1.75  # sinks into the wall (contact force 62.5 m/s² per m)


def test_remove_at_goal_stops_rows():
    df = load_scenario(SCEN / "OneWayFlow40-ORCA.xml").run().trajectories
    n_rows = df.groupby(S.AGENT_ID).size()
    assert n_rows.max() < 400 and n_rows.nunique() > 1


@pytest.mark.parametrize("toric", [False, True])
def test_grid_neighbours_match_brute_force(toric):
    rng = np.random.default_rng(0)
    p = rng.uniform(-5, 5, size=(300, 2))
    indptr, nbr, rel = neighbour_csr(p, 1.3, toric=toric, width_m=10.0, height_m=10.0)
    d = p[None, :, :] - p[:, None, :]
    if toric:
        d -= 10.0 * np.round(d / 10.0)
    close = (np.linalg.norm(d, axis=2) <= 1.3) & ~np.eye(300, dtype=bool)
    for i in range(300):
        got = nbr[indptr[i]:indptr[i + 1]]
        assert sorted(got) == list(np.flatnonzero(close[i]))
        np.testing.assert_allclose(rel[indptr[i]:indptr[i + 1]], d[i, got])


def test_dutra_exact_head_on_both_reach_their_goals():
    # the shipped 1to1-180Degrees-Dutra: exactly head-on on y = 0; the sideways central
    # difference is 0 by symmetry, the ridge rule turns the agents counterclockwise (UMANS's
    # run: both at their goals at 8.8 s)
    sim = load_scenario(SCEN / "1to1-180Degrees-Dutra.xml")
    res = sim.run()
    assert res.metrics["reached_goal"] == 2 and np.all(sim.reach_time < 12.0)
    assert res.metrics["max_overlap_m"] <= 0.0
    df = res.trajectories
    a0, a1 = (df[df[S.AGENT_ID] == k] for k in (0, 1))
    assert a0[S.X].min() > -5.0 and a1[S.X].max() < 5.0  # never walks away from its goal
    np.testing.assert_allclose(a0[S.Y].to_numpy(), -a1[S.Y].to_numpy(), atol=1e-9)  # point symmetry
    assert a0[S.Y].abs().max() > 0.3  # they pass each other sideways


def test_umans_bugs_orca_leaves_the_circle10_ring_late_as_umans():
    # UMANS's single-precision state and overlap arithmetic, no symmetry-breaking draw: the
    # ring forms and dissolves late (UMANS's own run: every agent home, the last at ≈ 88-89 s)
    spec = load_scenario_spec(SCEN / "Circle10-ORCA.xml", umans_bugs=True)
    assert spec.umans_bugs and spec.policies[0].costs[0].perturbation_mps == 0.0
    sim = Simulation(spec)
    m = sim.run().metrics
    assert m["reached_goal"] == 10
    assert 60.0 < m["last_arrival_s"] < 100.0
    np.testing.assert_array_equal(sim.pos, sim.pos.astype(np.float32))
