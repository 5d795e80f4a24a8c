"""Behaviour of the engine on our scenario files: UMANS's head-on standstill,
circles, toric wrap."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from crowdkit import schema as S
from crowdkit.sim import Simulation, load_scenario, load_scenario_spec
from crowdkit.sim.neighbours import nearest_neighbours, neighbour_csr
from crowdkit.sim.output import write_umans_csv
from crowdkit.sim.scenario import with_policy

SCEN = Path(__file__).resolve().parents[2] / "crowdkit" / "sim" / "scenarios"


@pytest.mark.parametrize("umans_bugs, eps", [(True, None), (False, 0.0)])
def test_head_on_social_forces_standstill_like_umans(umans_bugs, eps):
    # UMANS's run of 1to1-180Degrees-SocialForces: both agents stop at x ≈ ±0.27 m and never pass.
    # At the standstill the goal pull (v_pref/τ)Δt = 0.26 m/s equals the contact push
    # (5000/80)·overlap·Δt, so overlap = 0.0416 m and |x| = 0.3 − 0.0208 = 0.2792 m. Reproduced
    # with --umans-bugs (ε = 0) and by the default arithmetic without the symmetry-breaking draw.
    res = load_scenario(SCEN / "1to1-180Degrees-SocialForces.xml", umans_bugs=umans_bugs,
                        symmetry_breaking_mps=eps).run()
    df = res.trajectories
    a0, a1 = (df[df[S.AGENT_ID] == k] for k in (0, 1))
    # UMANS's measured first rows: 0.1,-4.974,0 and 0.2,-4.9272,0
    np.testing.assert_allclose(a0[[S.T, S.X, S.Y]].to_numpy()[:2],
                               [[0.1, -4.974, 0], [0.2, -4.9272, 0]],
                               atol=1e-6 if umans_bugs else 1e-9)
    assert np.all(a0[S.X].to_numpy() < a1[S.X].to_numpy())  # they never pass each other
    last = df.groupby(S.AGENT_ID).tail(1)
    np.testing.assert_allclose(np.abs(last[S.X]), 0.3 - 0.5 * 1.3 / 0.5 * 0.1 / (5000 / 80 * 0.1),
                               atol=1e-6)
    np.testing.assert_allclose(last[S.Y], 0.0)
    assert np.all(np.abs(last[S.VX]) < 1e-6)
    assert res.metrics["reached_goal"] == 0


@pytest.mark.parametrize("seed", [0, 1])
def test_head_on_social_forces_pass_with_the_symmetry_breaking_draw(seed):
    # the default mode (ε = 0.01 m/s): the draw moves the pair off the centre line and they pass
    # (measured, seeds 0-3: both at their goals at 8.9-9.1 s; never closer than 0.07 m overlap)
    sim = load_scenario(SCEN / "1to1-180Degrees-SocialForces.xml", seed=seed)
    m = sim.run().metrics
    assert m["reached_goal"] == 2 and m["last_arrival_s"] < 10.0
    assert m["max_overlap_m"] < 0.1


@pytest.mark.parametrize("name", ["Circle25-SocialForces", "Circle25-PowerLaw",
                                  "Circle25-FOEAvoidance", "Circle50-SocialForces"])
def test_umans_bugs_force_models_stall_in_umans_symmetric_circles(name):
    # UMANS's exactly symmetric Circle25/50: UMANS's runs of PowerLaw, SocialForces and
    # FOEAvoidance stall (0-1 agents at the goal after 100 s, most still moving): its neighbour
    # sums run in distance order (k-d tree), which keeps the rounding as symmetric as the layout.
    # Measured with --umans-bugs: 0/25 (21 moving), 1/25 (24), 1/25 (24), 0/50 (42)
    sim = load_scenario(SCEN / f"{name}.xml", umans_bugs=True)
    m = sim.run().metrics
    speed = np.linalg.norm(sim.vel, axis=1)
    assert m["reached_goal"] <= 1
    assert np.count_nonzero(speed > 0.05) > len(speed) / 2


# every policy gets every agent home in UMANS's circles in the default mode (seeds 0-3), except
# Dutra in Circle25/50 (24-25/25, 42-47/50) and FOEAvoidance in Circle50 (46-48/50), which also
# fail without the draw; seed 0, last arrivals (s): Circle10 ORCA 10.4, PowerLaw 12.5,
# SocialForces 18.3, FOEAvoidance 11.2, Dutra 11.3, Karamouzas 10.8, Moussaid 8.3, PLEdestrians
# 19.0, RVO 9.0; Circle25 20.0, 21.2, 24.1, 23.5, -, 33.2, 23.1, 26.8, 16.4; Circle50 31.4, 26.9,
# 28.1, -, -, 42.1, 24.3, 41.0, 19.3 (benchmarks/umans_circles.py)
HOME_IN_CIRCLES = [(n, p) for n in (10, 25, 50) for p in (
    "ORCA", "PowerLaw", "SocialForces", "FOEAvoidance", "Dutra", "Karamouzas", "Moussaid",
    "PLEdestrians", "RVO") if not (n > 10 and p == "Dutra")
                   and not (n == 50 and p == "FOEAvoidance")]


@pytest.mark.parametrize("n, policy", HOME_IN_CIRCLES)
def test_default_mode_policies_get_home_in_umans_circles(n, policy):
    spec = load_scenario_spec(SCEN / f"Circle{n}-ORCA.xml")
    pol = load_scenario_spec(SCEN / f"Circle25-{policy}.xml").policies[0]
    m = Simulation(with_policy(spec, pol)).run().metrics
    assert spec.end_time_s == 100.0
    assert m["reached_goal"] == n and m["last_arrival_s"] < 50.0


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
    # UMANS's policy (range 5 m, τ 5 s, global) on UMANS's circles, the shipped file run to its
    # (UMANS's) 100 s in the default mode: every agent home, the last at 10.4 / 20.0 / 31.4 s
    # (seed 0; 10.4-12.0, 15.6-20.0, 29.2-44.5 s over seeds 0-3)
    spec = load_scenario_spec(SCEN / f"Circle{n}-ORCA.xml")
    assert spec.end_time_s == 100.0
    sim = Simulation(spec)
    m = sim.run().metrics
    assert m["reached_goal"] == n
    assert np.nanmax(sim.reach_time) < 50.0
    # the infeasible-case LP only minimises the largest violation, then a_max clips the result:
    # the dense centre of the larger circles overlaps (measured 0.8 cm, 10.4 cm, 9.5 cm; RVO2 too)
    assert m["max_overlap_m"] < (0.01 if n == 10 else 0.15)


def test_orca_without_symmetry_breaking_keeps_the_circle10_ring():
    # RVO2's arithmetic alone (ε = 0): UMANS's ten agents close into a ring around the centre and
    # creep there (measured at 100 s: none home, 0.78 m < ‖x‖ < 1.17 m, speeds ≤ 2.1 mm/s), which
    # is why the default adds the symmetry-breaking draw
    sim = load_scenario(SCEN / "Circle10-ORCA.xml", symmetry_breaking_mps=0.0)
    m = sim.run().metrics
    assert m["reached_goal"] == 0
    r = np.linalg.norm(sim.pos, axis=1)
    assert np.all((r > 0.7) & (r < 1.2)) and np.abs(sim.vel).max() < 5e-3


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
def test_distance_ordered_neighbours(toric):
    p = np.random.default_rng(1).uniform(-5, 5, size=(300, 2))
    grid = neighbour_csr(p, 1.3, toric=toric, width_m=10.0, height_m=10.0)
    near = neighbour_csr(p, 1.3, toric=toric, width_m=10.0, height_m=10.0, by_distance=True)
    np.testing.assert_array_equal(grid[0], near[0])
    for i in range(300):
        a, b = slice(grid[0][i], grid[0][i + 1]), slice(near[0][i], near[0][i + 1])
        d = np.linalg.norm(near[2][b], axis=1)
        assert np.all(np.diff(d) >= 0) and sorted(grid[1][a]) == sorted(near[1][b])
        lookup = dict(zip(grid[1][a], map(tuple, grid[2][a])))
        assert all(lookup[j] == tuple(r) for j, r in zip(near[1][b], near[2][b]))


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
    # the parallel search (slots, then compaction) gives the serial one's lists, in its order
    from crowdkit.sim import _jit
    _jit.set_parallel(True)
    try:
        par = neighbour_csr(p, 1.3, toric=toric, width_m=10.0, height_m=10.0)
    finally:
        _jit.set_parallel(False)
    for a, b in zip((indptr, nbr, rel), par):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("eps", [0.0, None])
def test_dutra_exact_head_on_both_reach_their_goals(eps):
    # the shipped 1to1-180Degrees-Dutra: exactly head-on on y = 0. Without the symmetry-breaking
    # draw (ε = 0) the sideways central difference is 0 by symmetry and the ridge rule turns the
    # agents counterclockwise, point-symmetrically (both home at 9.5 s); with the default draw
    # both are home at 8.2 s (seed 0). UMANS's run: both at their goals at 8.8 s
    sim = load_scenario(SCEN / "1to1-180Degrees-Dutra.xml", symmetry_breaking_mps=eps)
    res = sim.run()
    assert res.metrics["reached_goal"] == 2 and np.all(sim.reach_time < 12.0)
    assert res.metrics["max_overlap_m"] <= 0.0
    df = res.trajectories
    a0, a1 = (df[df[S.AGENT_ID] == k] for k in (0, 1))
    assert a0[S.X].min() > -5.0 and a1[S.X].max() < 5.0  # never walks away from its goal
    if eps == 0.0:
        # point symmetry
        np.testing.assert_allclose(a0[S.Y].to_numpy(), -a1[S.Y].to_numpy(), atol=1e-9)
    assert a0[S.Y].abs().max() > 0.3  # they pass each other sideways


@pytest.mark.parametrize("n", [10, 25, 50])
def test_umans_bugs_orca_leaves_the_circle_rings_late_as_umans(n):
    # UMANS's single-precision state, neighbour order and overlap arithmetic, no symmetry-breaking
    # draw: the ring forms and dissolves late. UMANS's own runs: every agent home, the last at
    # ≈ 88-89 s in all three; measured here: 88.5, 90.3, 82.8 s
    spec = load_scenario_spec(SCEN / f"Circle{n}-ORCA.xml", umans_bugs=True)
    assert spec.umans_bugs and spec.symmetry_breaking_eps == 0.0
    sim = Simulation(spec)
    m = sim.run().metrics
    assert m["reached_goal"] == n
    assert 80.0 < m["last_arrival_s"] < 95.0
    np.testing.assert_array_equal(sim.pos, sim.pos.astype(np.float32))


@pytest.mark.parametrize("policy", ["ORCA", "SocialForces", "Moussaid"])
def test_symmetry_breaking_draw_added_to_the_new_velocity(policy):
    from tests.sim._helpers import make_ctx

    # agents 0 and 1 head-on 2 m apart, agent 2 alone (8 m away: beyond the 5 m range, within
    # the 10 m search), agent 3 at its goal next to them (v_p = 0: it stops, no draw)
    pol = load_scenario_spec(SCEN / f"Circle25-{policy}.xml").policies[0]
    pos = [[0, 0], [2, 0], [0, 8], [1, 1.5]]
    vel = [[1, 0], [-1, 0], [1, 0], [0, 0]]
    vpref = [[1.3, 0], [-1.3, 0], [1.3, 0], [0, 0]]
    sel = np.arange(4)
    off = make_ctx(pos, vel, vpref, seed=5)
    v0 = pol.new_velocity(off, sel)
    if policy != "Moussaid":  # no draw taken at ε = 0 (Moussaid's sampling takes none either)
        assert off.rng.random() == np.random.default_rng(5).random()
    on = make_ctx(pos, vel, vpref, seed=5)
    on.symmetry_breaking_mps = 0.01
    v1 = pol.new_velocity(on, sel)
    shift = np.linalg.norm(v1 - v0, axis=1)
    assert np.all((shift[:2] > 0) & (shift[:2] <= 0.01 + 1e-12))  # d/Δt within a_max, v_max
    assert shift[2] == 0.0 and np.all(v1[3] == 0.0)


@pytest.mark.parametrize("eps", [0.0, None])
def test_dutra_90_degrees_trap_released_by_the_draw(eps):
    # 1to1-90Degrees-Dutra run to 100 s: without the draw the two agents lock onto each other and
    # walk side by side along the diagonal, away from both goals (measured: at (12.2, 13.4) and
    # (13.4, 12.2) after 100 s); with the default draw both are home at 8.4 s (seeds 0-2)
    spec = load_scenario_spec(SCEN / "1to1-90Degrees-Dutra.xml", symmetry_breaking_mps=eps)
    sim = Simulation(dataclasses.replace(spec, end_time_s=100.0))
    m = sim.run().metrics
    if eps == 0.0:
        assert m["reached_goal"] == 0 and np.all(sim.pos.sum(axis=1) > 20.0)
    else:
        assert m["reached_goal"] == 2 and m["last_arrival_s"] < 10.0


@pytest.mark.parametrize("toric", [False, True])
def test_k_nearest_neighbours_match_brute_force(toric):
    # RVO2's maxNeighbors query: the k nearest within the range, nearest first
    p = np.random.default_rng(2).uniform(-5, 5, size=(300, 2))
    csr = neighbour_csr(p, 3.0, toric=toric, width_m=10.0, height_m=10.0)
    indptr, nbr, rel = nearest_neighbours(*csr, 1.0, 4)
    d = p[None, :, :] - p[:, None, :]
    if toric:
        d -= 10.0 * np.round(d / 10.0)
    dist = np.linalg.norm(d, axis=2) + np.where(np.eye(300, dtype=bool), np.inf, 0.0)
    for i in range(300):
        want = [j for j in np.argsort(dist[i], kind="stable")[:4] if dist[i, j] <= 1.0]
        assert list(nbr[indptr[i]:indptr[i + 1]]) == want
        np.testing.assert_allclose(rel[indptr[i]:indptr[i + 1]], d[i, want])
    assert 0 < (np.diff(indptr) < 4).sum() < 300  # some agents have fewer than 4 within 1 m
