import numpy as np
import pytest

from crowdkit.errors import InputError
from crowdkit.grid import Grid
from crowdkit.imputation.likelihood import compute_likelihood
from crowdkit.imputation.sampling import ImputationParams, impute_crowd
from crowdkit.imputation.territory import compute_territories

from .conftest import PolarHistograms, lane_histograms, shape_pdf


def _corridor_scene():
    """Robot in a corridor with a shadow behind each detected agent (cells beyond 8 m blind too)."""
    grid = Grid(-8.0, -2.0, 128, 32)
    X, Y = grid.centers()
    robot = np.array([0.0, 0.0])
    agents = np.array([[1.2, 0.3], [-1.5, -0.4], [2.5, -1.0], [-3.0, 1.2]])
    v = np.array([[1.0, 0.0], [1.0, 0.1], [-1.0, 0.0], [-0.9, 0.0]])
    blind = np.hypot(X - robot[0], Y - robot[1]) > 8.0
    for a in agents:   # cells whose bearing from the robot passes within 0.25 m of a, behind it
        d = a - robot
        r = np.hypot(*d)
        along = ((X - robot[0]) * d[0] + (Y - robot[1]) * d[1]) / r
        across = np.abs((X - robot[0]) * d[1] - (Y - robot[1]) * d[0]) / r
        blind |= (along > r) & (across < 0.25 * along / r + 0.05)
    return grid, blind, robot, agents, v, np.array([0, 0, 1, 1])


def _run(seed, hist=None, **kw):
    grid, blind, robot, agents, v, c = _corridor_scene()
    params = ImputationParams(**kw)
    return impute_crowd(grid=grid, blind=blind, robot_xy=robot, robot_v=[1.0, 0.0],
                        agents_xy=agents, agents_v=v, community=c,
                        histograms=hist or lane_histograms(), params=params, seed=seed,
                        robot_community=0)


def _check_placements(hyps, min_sep=0.5):
    grid, blind, robot, agents, _, _ = _corridor_scene()
    for h in hyps:
        if len(h.positions) == 0:
            continue
        iy, ix, inside = grid.cell_of(h.positions)
        assert inside.all() and blind[iy, ix].all()             # never where the robot sees
        pts = np.vstack([robot, agents, h.positions])
        d = np.hypot(*(pts[:, None, :] - pts[None, :, :]).transpose(2, 0, 1))
        np.fill_diagonal(d, np.inf)
        assert d.min() >= min_sep                                # never on top of anyone


def test_never_in_a_visible_cell_nor_on_top_of_another_agent():
    n_placed = 0
    for seed in range(25):
        hyps = _run(seed)
        _check_placements(hyps)
        n_placed += sum(len(h.positions) for h in hyps)
    assert n_placed > 100   # the check above had something to check
    flat = PolarHistograms(np.ones(shape_pdf()), np.ones(shape_pdf()))
    for seed in range(3):
        _check_placements(_run(seed, flat, max_agents=60))


def test_same_seed_same_hypotheses_different_seeds_differ():
    a, b, c = _run(7), _run(7), _run(8)
    assert len(a) == 5
    for ha, hb in zip(a, b):
        assert np.array_equal(ha.positions, hb.positions)
        assert np.array_equal(ha.community, hb.community)
    assert any(not np.array_equal(ha.positions, hc.positions) for ha, hc in zip(a, c))
    # the H streams of one call are independent, so the hypotheses differ among themselves
    assert len({h.positions.tobytes() for h in a}) > 1


@pytest.mark.parametrize("scale", ["absolute", "relative"])
def test_eps_s_rule_stops_when_q_near_the_robot_is_low(scale):
    grid, blind, robot, agents, v, c = _corridor_scene()
    hist = lane_histograms()
    X, Y = grid.centers()
    near = np.hypot(X - robot[0], Y - robot[1]) <= 8.0
    for h in _run(3, eps_scale=scale):
        assert h.stop_reason == "eps_s"
        xy = np.vstack([robot, agents, h.positions])
        vv = np.vstack([[1.0, 0.0], v, h.velocities])
        cc = np.concatenate([[0], c, h.community])
        t = compute_territories(grid=grid, agents_xy=xy[:5], agents_v=vv[:5], community=cc[:5])
        q = compute_likelihood(grid=grid, blind=blind, territory_labels=t.labels, agents_xy=xy,
                               agents_v=vv, community=cc, histograms=hist)
        d_min = np.min(np.hypot(X[..., None] - xy[:, 0], Y[..., None] - xy[:, 1]), axis=-1)
        q[d_min < 0.5] = 0.0
        eps = 0.5 if scale == "absolute" else 0.5 * h.q[near].max()
        assert q[near].max() < eps
        assert len(h.positions) > 0


def test_imputed_agents_take_their_communitys_velocity():
    _, _, _, _, v, c = _corridor_scene()
    members = {0: np.vstack([[1.0, 0.0], v[c == 0]]).mean(0), 1: v[c == 1].mean(0)}
    hyps = _run(11)
    assert sum(len(h.positions) for h in hyps) > 0
    for h in hyps:
        for com, vel in zip(h.community, h.velocities):
            assert np.allclose(vel, members[int(com)])


def test_reference_options_fixed_tries_single_hypothesis_distance_rule():
    grid, blind, robot, agents, _, _ = _corridor_scene()
    hyps = _run(5, stop_rule="n_tries", n_tries=12, n_hypotheses=1, rejection="distance",
                draw_region="grid")
    assert len(hyps) == 1
    h = hyps[0]
    assert h.n_draws == 12 and h.stop_reason == "n_tries" and len(h.positions) <= 12
    pts = np.vstack([robot, agents])
    for p in h.positions:    # each accepted draw had its nearest agent within [0.7, 5] m
        d = np.hypot(*(pts - p).T).min()
        assert 0.7 <= d <= 5.0
        pts = np.vstack([pts, p])


def test_robot_alone_and_nothing_occluded():
    grid = Grid(-4.0, -4.0, 64, 64)
    X, Y = grid.centers()
    blind = X > 1.0
    hyps = impute_crowd(grid=grid, blind=blind, robot_xy=[0, 0], robot_v=[1, 0],
                        agents_xy=np.empty((0, 2)), agents_v=np.empty((0, 2)),
                        community=np.empty(0, dtype=np.int64), histograms=lane_histograms(),
                        seed=0)
    assert len(hyps) == 5 and all(len(h.positions) > 0 for h in hyps)
    none = impute_crowd(grid=grid, blind=np.zeros(grid.shape, bool), robot_xy=[0, 0],
                        robot_v=[1, 0], agents_xy=[[1, 1]], agents_v=[[1, 0]],
                        community=np.array([0]), histograms=lane_histograms(), seed=0)
    assert all(len(h.positions) == 0 and h.stop_reason == "empty" for h in none)
    assert np.all(none[0].q == 0)


def test_uninformative_histograms_fill_the_blind_spot_up_to_the_cap():
    flat = PolarHistograms(np.ones(shape_pdf()), np.ones(shape_pdf()))
    hyps = _run(0, flat, max_agents=40, n_hypotheses=2)
    for h in hyps:
        # q = B: every blind cell keeps q = 1 > eps_s until packed, so the cap ends the loop
        assert h.stop_reason == "max_agents" and len(h.positions) == 40
    _check_placements(hyps)


def test_bad_arguments():
    grid, blind, robot, agents, v, c = _corridor_scene()
    ok = dict(grid=grid, blind=blind, robot_xy=robot, robot_v=[1, 0], agents_xy=agents,
              agents_v=v, community=c, histograms=lane_histograms())
    with pytest.raises(InputError, match="community"):
        impute_crowd(**{**ok, "community": c[:2]})
    with pytest.raises(InputError, match="seed"):
        impute_crowd(**ok, seed=-1)
    with pytest.raises(InputError, match="blind"):
        impute_crowd(**{**ok, "blind": blind.astype(float)})
    with pytest.raises(InputError, match="robot"):
        impute_crowd(**{**ok, "robot_xy": [np.nan, 0]})
    with pytest.raises(InputError):
        ImputationParams(stop_rule="forever")


@pytest.mark.parametrize("opts", [
    {}, {"eps_scale": "relative"}, {"r_s_m": 0.0},
    {"stop_rule": "n_tries", "rejection": "distance", "draw_region": "grid", "r_s_m": 1.0},
    {"max_agents": 7}, {"max_draws": 5},
])
def test_numba_kernel_matches_its_numpy_twin(opts):
    grid, blind, robot, agents, v, c = _corridor_scene()
    flat = PolarHistograms(np.ones(shape_pdf()), np.ones(shape_pdf()))
    for hist in (lane_histograms(), flat):
        kw = dict(grid=grid, blind=blind, robot_xy=robot, robot_v=[1.0, 0.0], agents_xy=agents,
                  agents_v=v, community=c, histograms=hist, robot_community=0,
                  params=ImputationParams(n_hypotheses=2, **{"max_agents": 50, **opts}), seed=4)
        fast, slow = impute_crowd(**kw), impute_crowd(**kw, _engine="numpy")
        for a, b in zip(fast, slow):
            assert np.array_equal(a.positions, b.positions)
            assert np.array_equal(a.community, b.community)
            assert (a.n_draws, a.stop_reason) == (b.n_draws, b.stop_reason)
