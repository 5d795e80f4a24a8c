import numpy as np
import pytest

from crowdkit.errors import InputError
from crowdkit.grid import Grid
from crowdkit.imputation.likelihood import compute_likelihood, update_likelihood
from crowdkit.imputation.sampling import ImputationParams, impute_crowd

from .conftest import PolarHistograms, lane_histograms, shape_pdf


def _known_pdfs():
    nr, nt = shape_pdf()
    ir, it = np.meshgrid(np.arange(nr), np.arange(nt), indexing="ij")
    return 1.0 + ir + 0.01 * it, 0.5 + 0.0 * ir   # strong varies with (rho, theta); absent 0.5


def test_q_is_zero_where_visible_and_the_strong_pdf_in_blind_spots():
    grid = Grid(-6.0, -6.0, 96, 96)
    X, Y = grid.centers()
    blind = Y > 0.3                       # the half-plane y > 0.3 is hidden
    strong, absent = _known_pdfs()
    hist = PolarHistograms(strong, absent)
    labels = np.zeros(grid.shape, dtype=np.int64)
    # one agent at the origin walking along +y: its frame's x axis is the world's +y
    q = compute_likelihood(grid=grid, blind=blind, territory_labels=labels, agents_xy=[[0.0, 0.0]],
                           agents_v=[[0.0, 1.0]], community=[0], histograms=hist)
    assert np.all(q[~blind] == 0.0)
    # cell centred at (0.0625, 2.0625): delta = (2.0625, -0.0625), rho bin 8, angle bin 17
    iy, ix, _ = grid.cell_of(np.array([[0.0625, 2.0625]]))
    assert q[iy[0], ix[0]] == pytest.approx(strong[8, 17])
    # cell straight to the agent's left (world -x): delta = (0.5.., +3.06), angle ~ +80 deg
    iy, ix, _ = grid.cell_of(np.array([[-3.0625, 0.5625]]))
    rho = np.hypot(3.0625, 0.5625)
    ang = np.degrees(np.arctan2(3.0625, 0.5625))
    assert q[iy[0], ix[0]] == pytest.approx(strong[int(rho / 0.25), int((ang + 180) // 10)])
    # beyond the 5 m range the histogram pads with 1
    far = blind & (np.hypot(X, Y) > 5.01)
    assert np.all(q[far] == 1.0)


def test_absent_pdf_applies_outside_the_agents_territory():
    grid = Grid(-4.0, -4.0, 64, 64)
    X, _ = grid.centers()
    blind = np.ones(grid.shape, dtype=bool)
    labels = np.where(X > 1.0, 1, 0)
    strong, absent = _known_pdfs()
    q = compute_likelihood(grid=grid, blind=blind, territory_labels=labels, agents_xy=[[0.0, 0.0]],
                           agents_v=[[1.0, 0.0]], community=[0],
                           histograms=PolarHistograms(strong, absent))
    assert np.all(q[(X > 1.0) & (np.hypot(X, grid.centers()[1]) < 4.9)] == 0.5)
    assert np.all(q[X < 1.0] >= 1.0)


def test_incremental_update_equals_recomputing_with_the_new_agent():
    grid = Grid(-5.0, -3.0, 80, 48)
    X, Y = grid.centers()
    blind = (X > 0.5) | (Y < -1.0)
    labels = np.where(Y > 0, 0, 1)
    hist = lane_histograms()
    xy = np.array([[0.0, 0.0], [1.5, 0.7], [-2.0, -1.5]])
    v = np.array([[1.0, 0.0], [0.8, 0.3], [-1.0, 0.0]])
    c = np.array([0, 0, 1])
    q2 = compute_likelihood(grid=grid, blind=blind, territory_labels=labels, agents_xy=xy[:2],
                            agents_v=v[:2], community=c[:2], histograms=hist)
    q3 = compute_likelihood(grid=grid, blind=blind, territory_labels=labels, agents_xy=xy,
                            agents_v=v, community=c, histograms=hist)
    up = update_likelihood(q=q2, grid=grid, territory_labels=labels, agent_xy=xy[2],
                           agent_v=v[2], agent_community=1, histograms=hist)
    assert np.allclose(up, q3)
    assert q3[blind].max() > 0 and np.any(q3 != q2)


def test_sampler_q_matches_compute_likelihood():
    grid = Grid(-6.0, -4.0, 96, 64)
    X, Y = grid.centers()
    blind = np.hypot(X - 2.0, Y) < 2.5
    hist = lane_histograms()
    params = ImputationParams(n_hypotheses=1, min_separation_m=0.0)
    hyp = impute_crowd(grid=grid, blind=blind, robot_xy=[0.0, 0.0], robot_v=[1.0, 0.0],
                       agents_xy=[[1.0, 0.2]], agents_v=[[1.0, 0.0]], community=np.array([0]),
                       histograms=hist, params=params, robot_community=0)
    from crowdkit.imputation.territory import compute_territories
    t = compute_territories(grid=grid, agents_xy=[[0, 0], [1.0, 0.2]],
                            agents_v=[[1, 0], [1, 0]], community=np.array([0, 0]))
    q = compute_likelihood(grid=grid, blind=blind, territory_labels=t.labels,
                           agents_xy=[[0, 0], [1.0, 0.2]], agents_v=[[1, 0], [1, 0]],
                           community=[0, 0], histograms=hist)
    assert np.allclose(hyp[0].q, q)


def test_real_tie_histograms_class_works_as_the_lookup():
    from crowdkit.ties.histogram import RHO_EDGES_M, THETA_EDGES_RAD, TieHistograms

    nr, nt = len(RHO_EDGES_M) - 1, len(THETA_EDGES_RAD) - 1
    strong = np.zeros((nr, nt))
    strong[4, 18] = 10.0                 # all strong ties 1.0-1.25 m straight ahead
    absent = np.ones((nr, nt))
    hist = TieHistograms(RHO_EDGES_M, THETA_EDGES_RAD, strong, absent)
    grid = Grid(-6.0, -6.0, 96, 96)
    blind = np.ones(grid.shape, dtype=bool)
    q = compute_likelihood(grid=grid, blind=blind, territory_labels=np.zeros(grid.shape, int),
                           agents_xy=[[0.0, 0.0]], agents_v=[[1.0, 0.0]], community=[0],
                           histograms=hist)
    iy, ix, _ = grid.cell_of(np.array([[1.0625, 0.0625]]))
    assert q[iy[0], ix[0]] == pytest.approx(hist.pdf("strong")[4, 18])
    assert q[iy[0], ix[0]] > 1.0
    X, Y = grid.centers()
    assert np.all(q[np.hypot(X, Y) < 0.99] == 0.0)     # no strong tie that close
    assert np.all(q[np.hypot(X, Y) > 5.01] == 1.0)      # padding


def test_bad_inputs_name_the_argument():
    grid = Grid(0, 0, 8, 8)
    ok = dict(grid=grid, blind=np.ones(grid.shape, bool),
              territory_labels=np.zeros(grid.shape, int),
              agents_xy=[[0.5, 0.5]], agents_v=[[0, 0]], community=[0],
              histograms=lane_histograms())
    with pytest.raises(InputError, match="blind"):
        compute_likelihood(**{**ok, "blind": np.ones((3, 3), bool)})
    with pytest.raises(InputError, match="boolean"):
        compute_likelihood(**{**ok, "blind": np.ones(grid.shape)})
    with pytest.raises(InputError, match="lookup"):
        compute_likelihood(**{**ok, "histograms": object()})


def test_styled_lookup_and_invalid_pdf_values():
    from crowdkit.imputation.likelihood import StyledLookup
    from crowdkit.ties.histogram import RHO_EDGES_M, THETA_EDGES_RAD, TieHistograms

    rng = np.random.default_rng(0)
    counts = rng.integers(0, 20, size=(len(RHO_EDGES_M) - 1, len(THETA_EDGES_RAD) - 1))
    hist = TieHistograms(RHO_EDGES_M, THETA_EDGES_RAD, counts.astype(float), counts.astype(float))
    ref = StyledLookup(hist, {"style": "reference"})
    grid = Grid(-6.0, -6.0, 96, 96)
    kw = dict(grid=grid, blind=np.ones(grid.shape, bool),
              territory_labels=np.zeros(grid.shape, int),
              agents_xy=[[0.0, 0.0]], agents_v=[[1.0, 0.0]], community=[0])
    q = compute_likelihood(**kw, histograms=ref)
    iy, ix, _ = grid.cell_of(np.array([[1.0625, 0.0625]]))
    assert q[iy[0], ix[0]] == pytest.approx(hist.pdf("strong", "reference")[4, 18])
    assert q.max() <= 1.05   # the reference pdf is clipped to [0, 1.05]
    bad = PolarHistograms(-np.ones(shape_pdf()), np.ones(shape_pdf()))
    with pytest.raises(InputError, match="negative or non-finite"):
        compute_likelihood(**kw, histograms=bad)
