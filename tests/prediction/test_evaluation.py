import numpy as np
import pandas as pd
import pytest

from crowdkit.errors import InputError
from crowdkit.prediction import windows_from_arrays
from crowdkit.prediction.baselines import constant_velocity_samples
from crowdkit.prediction.evaluation import (
    Method,
    baseline_methods,
    benchmark_table,
    evaluate_benchmark,
    format_cells,
    goals,
    nll_subset,
    per_agent_nll,
    published_table,
)
from crowdkit.prediction.published import PUBLISHED

SOCIALWAYS = {"k": 20, "min_agents": 1, "cv_lag": 2}
SGAN = {"k": 20, "min_agents": 2, "cv_lag": 1}


def _gaussian_method(mean, cov):
    """Samples of the 2-d Gaussian N(mean, cov), the same at every step and for every agent."""
    chol = np.linalg.cholesky(cov)

    def draw(ws, k, seed):
        z = np.random.default_rng(seed).standard_normal((k, len(ws), ws.fut.shape[1], 2))
        return mean + z @ chol.T

    return Method("gauss", draw)


def test_kde_nll_at_2000_samples_matches_the_closed_form():
    """Samples of N(mu, S): Scott's KDE with n = 2000 samples estimates N(mu, S (1 + n^-1/3))
    (the kernel covariance is n^-1/3 times the sample covariance), whose NLL at x is closed form."""
    mean, cov = np.array([1.0, -0.5]), np.array([[0.09, 0.03], [0.03, 0.04]])
    rng = np.random.default_rng(0)
    # (N, T, 2), in the bulk
    truth = mean + rng.multivariate_normal([0, 0], 0.5 * cov, size=(40, 12))
    ws = windows_from_arrays(np.zeros((40, 8, 2)), truth, dt_s=0.4)
    ours = per_agent_nll(_gaussian_method(mean, cov), ws, n_samples=2000, seed=3)

    def nll(c):
        d = truth - mean
        maha = np.einsum("ntj,jk,ntk->nt", d, np.linalg.inv(c), d)
        return (0.5 * maha + np.log(2 * np.pi) + 0.5 * np.log(np.linalg.det(c))).mean(axis=1)

    smoothed = nll(cov * (1 + 2000 ** (-1 / 3)))
    assert np.abs(ours - smoothed).max() < 0.08  # Monte-Carlo error of 2000 samples
    assert abs(ours.mean() - smoothed.mean()) < 0.02
    # 20 samples estimate a broader density (n^-1/3 = 0.37): the sample count changes the number.
    few = per_agent_nll(_gaussian_method(mean, cov), ws, n_samples=20, seed=3)
    assert few.mean() - ours.mean() > 0.1


def test_per_window_and_per_agent_minimum_on_two_agents():
    """One window of two agents, K = 2: sample 0 is right for agent a and 1 m off for b, sample 1
    the reverse (and 3 m off for a). Per agent each takes its own best (0 and 0); per window one
    sample serves both: sample 0 (sum 1) beats sample 1 (sum 3), so a scores 0 and b 1."""
    fut = np.zeros((2, 12, 2))
    fut[1] += [10.0, 0.0]
    pred = np.stack([fut + [[[0.0, 0.0]], [[0.0, 1.0]]], fut + [[[0.0, 3.0]], [[0.0, 0.0]]]])
    ws = windows_from_arrays(np.zeros((2, 8, 2)), fut, dt_s=0.4, group=np.array([0, 0]))
    fixed = Method("two", lambda w, k, s: pred, fixed_k=2)
    table = evaluate_benchmark(ws, {"p": {"k": 2, "min_agents": 1, "cv_lag": 1}}, [fixed],
                               nll_samples=2)
    row = table.set_index(["reduce", "scene"]).loc[:, ["ade", "fde"]]
    assert tuple(row.loc[("best_of_k", "all")]) == (0.0, 0.0)
    assert tuple(row.loc[("best_of_k_window", "all")]) == (0.5, 0.5)
    assert tuple(row.loc[("mean_of_k", "all")]) == (1.0, 1.0)  # a: (0 + 3) / 2, b: (1 + 0) / 2


def test_every_method_gets_every_measure_under_every_protocol(hotel):
    test = hotel.test.subset(hotel.test.group < hotel.test.group[120])
    methods = lambda record: [_gaussian_method(np.zeros(2), np.eye(2)),  # noqa: E731
                              *baseline_methods(record, sigma_deg=25.0)]
    table = evaluate_benchmark(test, {"socialways": SOCIALWAYS, "sgan": SGAN}, methods,
                               nll_samples=50, nll_agents=30, seed=0)
    overall = table[table["scene"] == "all"]
    assert set(overall["reduce"]) == {"best_of_k", "best_of_k_window", "mean_of_k", "kde_nll"}
    assert len(overall) == 2 * 4 * 4  # protocols x methods x measures
    nll = overall[overall["reduce"] == "kde_nll"].set_index(["protocol", "method"])
    assert (nll.loc[("socialways", "gauss"), "samples"] == 50
            and nll.loc[("socialways", "cv_k"), "agents"] >= 30)
    assert np.isnan(nll.loc[("socialways", "cv"), "nll"]) and np.isfinite(nll.loc[("socialways",
                                                                                   "cv_k"), "nll"])
    best = overall[overall["reduce"] == "best_of_k"].set_index(["protocol", "method"])
    # The sgan protocol drops lone pedestrians; the CV lag follows the record.
    assert (best.loc[("sgan", "cv"), "agents"] < best.loc[("socialways", "cv"), "agents"]
            == len(test))
    det = overall[(overall["method"] == "cv")
                  & (overall["protocol"] == "socialways")].set_index("reduce")
    assert (det.loc["best_of_k", "ade"] == det.loc["mean_of_k", "ade"]
            == det.loc["best_of_k_window", "ade"])


def test_nll_subset_takes_whole_windows_and_is_seeded(hotel):
    ws = hotel.test
    mask = nll_subset(ws, n_agents=100, seed=0)
    assert 100 <= mask.sum() < 100 + np.bincount(ws.group).max()
    for g in np.unique(ws.group[mask]):
        assert mask[ws.group == g].all()
    np.testing.assert_array_equal(mask, nll_subset(ws, n_agents=100, seed=0))
    assert not np.array_equal(mask, nll_subset(ws, n_agents=100, seed=1))
    assert nll_subset(ws, n_agents=None, seed=0).all()
    with pytest.raises(InputError):
        nll_subset(ws, n_agents=0, seed=0)


def _results(values):
    """results.csv-like tables from {benchmark: {method: (ade, fde, nll)}} for both protocols."""
    out = {}
    for bench, per_method in values.items():
        rows = []
        for protocol in ("socialways", "sgan"):
            for method, (ade, fde, nll) in per_method.items():
                for reduce in ("best_of_k", "best_of_k_window", "mean_of_k"):
                    rows.append({"protocol": protocol, "method": method, "reduce": reduce,
                                 "scene": "all", "ade": ade, "fde": fde, "nll": np.nan})
                rows.append({"protocol": protocol, "method": method, "reduce": "kde_nll",
                             "scene": "all", "ade": np.nan, "fde": np.nan, "nll": nll})
        out[bench] = pd.DataFrame(rows)
    return out


def test_tables_average_over_benchmarks_and_goals_count_wins():
    good = {"socialways": (0.2, 0.3, 0.5), "cv": (0.5, 1.0, np.nan), "cv_k": (0.4, 0.8, 2.0),
            "anchors_k20": (0.25, 0.35, 1.0)}
    worse = {**good, "socialways": (0.3, 0.34, 0.5)}  # loses on ADE to the anchors
    results = _results({"eth": good, "hotel": worse, "univ": good, "zara1": good, "zara2": worse})
    table = benchmark_table(results, protocol="socialways", reduce="best_of_k")
    assert list(table.columns) == ["eth", "hotel", "univ", "zara1", "zara2", "avg"]
    assert table.loc["socialways", "avg"] == pytest.approx((0.24, 0.316))
    assert format_cells(table).loc["cv", "eth"] == "0.50/1.00"
    g = goals(results).set_index("goal")
    assert g["met"].tolist() == [False, False, True, False, True, True]
    assert g["measured"].iloc[0] == "3 of 5 (eth, univ, zara1)"
    # over more results (e.g. unseen-place folds) a goal needs 4/5 of them, rounded up
    ten = _results({f"f{i}": good if i < 8 else worse for i in range(10)})
    g = goals(ten).set_index("goal")
    assert g.index[0].endswith(">= 8 of 10") and g["met"].iloc[0]
    ten = _results({f"f{i}": good if i < 7 else worse for i in range(10)})
    assert not goals(ten)["met"].iloc[0]


def test_published_numbers_carry_source_and_counting():
    for p in PUBLISHED:
        assert p.counting in ("agent", "window") and p.source and p.difference and p.checked
        assert p.average is not None
    zoo = next(p for p in PUBLISHED if "released" in p.method)
    assert zoo.average == pytest.approx((0.53, 1.036))
    t = published_table(_results({b: {"socialways": (0.2, 0.3, 0.5), "cv": (0.5, 1.0, np.nan),
                                       "cv_k": (0.4, 0.8, 2.0)} for b in ("eth", "hotel")}))
    assert len(t) == len(PUBLISHED) and t["ours avg"].notna().all()


def test_a_method_built_per_record_is_drawn_per_record_and_a_shared_one_once(hotel):
    """Samples are reused across protocols only for the same Method object: a CV-K whose lag
    follows the record scores under the second protocol as evaluated alone, and a method passed
    to every record is drawn once (once for its best-of-K samples, once per NLL chunk)."""
    test = hotel.test.subset(hotel.test.group < hotel.test.group[120])
    calls = []
    shared = Method("shared", lambda ws, k, s: calls.append(len(ws)) or
                    constant_velocity_samples(ws.obs, n_pred=12, k=k, seed=s))

    def methods(record):
        lagged = Method("cv_k_lag", lambda ws, k, s: constant_velocity_samples(
            ws.obs, n_pred=12, k=k, lag=int(record["cv_lag"]), seed=s))
        return [shared, lagged]

    both = evaluate_benchmark(test, {"socialways": SOCIALWAYS, "sgan": SGAN}, methods,
                              nll_samples=20, nll_agents=30)
    draws_both = len(calls)
    alone = evaluate_benchmark(test, {"sgan": SGAN}, methods, nll_samples=20, nll_agents=30)
    pd.testing.assert_frame_equal(both[both["protocol"] == "sgan"].reset_index(drop=True), alone)
    assert calls[0] == len(test) and len(calls) == 2 * draws_both  # two protocols, one draw
