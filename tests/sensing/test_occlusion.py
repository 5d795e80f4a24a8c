"""Occlusion ratio per pedestrian, D4.3 categories and their summary."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from crowdkit.errors import InputError
from crowdkit.sensing.lidar import lidar_scan
from crowdkit.sensing.occlusion import (
    CATEGORIES,
    occlusion_category,
    occlusion_table,
    summarize_occlusion,
)

N = 720


def _rays_within(c, r, origin=(0.0, 0.0)):
    th = -np.pi + np.arange(N) * 2 * np.pi / N
    w = np.asarray(c, float) - origin
    rel = (th - np.arctan2(w[1], w[0]) + np.pi) % (2 * np.pi) - np.pi
    return set(np.flatnonzero(np.abs(rel) < np.arcsin(r / np.hypot(*w))))


def test_three_body_hand_case():
    # A in front, B behind A and a little to the side (half hidden), C alone, D out of range
    a, b, c, d = (2.0, 0.0), (4.0, 0.45), (0.0, -3.0), (9.0, 9.0)
    s = lidar_scan(origin=(0, 0), heading=0.0, centers=[a, b, c, d], radii=0.25)
    ra, rb, rc = _rays_within(a, .25), _rays_within(b, .25), _rays_within(c, .25)
    tab = occlusion_table(scan=s, body_xy=[a, b, c, d], body_ids=[10, 11, 12, 13])
    assert tab["body_id"].tolist() == [10, 11, 12, 13]
    assert tab["alone_hits"].tolist() == [len(ra), len(rb), len(rc), 0]
    # B's seen rays: those of its interval that A (nearer) does not take
    assert tab["hits"].tolist() == [len(ra), len(rb - ra), len(rc), 0]
    assert 0 < len(rb - ra) < len(rb)
    np.testing.assert_allclose(tab["occlusion"].iloc[:3],
                               [0.0, 1 - len(rb - ra) / len(rb), 0.0], atol=1e-15)
    assert tab["in_range"].tolist() == [True, True, True, False]
    assert np.isnan(tab["occlusion"].iloc[3])  # out of range: NaN, not 100 %
    assert tab["detected"].tolist() == [True, True, True, False]
    np.testing.assert_allclose(tab["distance_m"], [2.0, np.hypot(4, .45), 3.0, np.hypot(9, 9)])
    # min_hits: B keeps only a few rays
    strict = occlusion_table(scan=s, body_xy=[a, b, c, d], min_hits=len(rb - ra) + 1)
    assert strict["detected"].tolist() == [True, False, True, False]


def test_fully_hidden_body_has_occlusion_one():
    s = lidar_scan(origin=(0, 0), heading=0.0, centers=[(1.0, 0.0), (3.0, 0.05)], radii=0.25)
    tab = occlusion_table(scan=s, body_xy=[(1.0, 0.0), (3.0, 0.05)])
    assert tab["occlusion"].tolist() == [0.0, 1.0]
    assert tab["detected"].tolist() == [True, False]
    assert occlusion_category(tab).tolist() == ["fully_visible", "fully_occluded"]


def test_category_edges_are_exact():
    alone = np.full(9, 20)
    hits = np.array([20, 18, 17, 11, 10, 4, 3, 1, 0])  # 0 10 15 45 50 80 85 95 100 %
    t = pd.DataFrame({"hits": hits, "alone_hits": alone})
    assert occlusion_category(t).tolist() == [
        "fully_visible", "fully_visible", "partially_occluded", "partially_occluded",
        "largely_occluded", "largely_occluded", "fully_occluded", "fully_occluded",
        "fully_occluded"]
    # from the fraction column alone the same edges hold despite 1 - 0.85 = 0.15000000000000002
    f = pd.DataFrame({"occlusion": 1 - hits / alone})
    assert occlusion_category(f).tolist() == occlusion_category(t).tolist()
    assert occlusion_category(pd.DataFrame({"occlusion": [np.nan]})).isna().all()


def test_summary_per_dataset_and_distance_bin():
    t = pd.DataFrame({
        "dataset": ["a", "a", "a", "a", "b", "b"],
        "distance_m": [0.5, 1.5, 1.2, 8.7, 3.0, 3.9],
        "hits": [10, 3, 0, 0, 17, 20],
        "alone_hits": [20, 20, 5, 0, 20, 20],
    })
    t["in_range"] = t["alone_hits"] > 0
    t["detected"] = t["hits"] >= 1
    s = summarize_occlusion(t)
    assert list(s.columns[:3]) == ["dataset", "scope", "distance_lo_m"]
    ov = s[s["scope"] == "overall"].set_index("dataset")
    # a: 50 % (largely), 85 % and 100 % (fully), one out of range
    assert ov.loc["a", "n_in_range"] == 3 and ov.loc["a", "n_out_of_range"] == 1
    assert ov.loc["a", list(CATEGORIES)].tolist() == [0.0, 0.0, 1 / 3, 2 / 3]
    assert ov.loc["a", "detected_fraction"] == pytest.approx(2 / 3)
    # b: 15 % (partially) and 0 % (fully visible)
    assert ov.loc["b", list(CATEGORIES)].tolist() == [0.5, 0.5, 0.0, 0.0]
    db = s[(s["scope"] == "distance") & (s["dataset"] == "a")].set_index("distance_lo_m")
    assert db.index.tolist() == [0.0, 1.0, 8.0]
    assert db.loc[1.0, "fully_occluded"] == 1.0 and db.loc[1.0, "n_in_range"] == 2
    assert db.loc[8.0, "n_out_of_range"] == 1 and np.isnan(db.loc[8.0, "fully_visible"])
    # every in-range fraction row sums to one
    full = s[s["n_in_range"] > 0]
    np.testing.assert_allclose(full[list(CATEGORIES)].sum(axis=1), 1.0)
    # an empty ``by`` pools everything; a wider bin merges rows
    pooled = summarize_occlusion(t, by=(), distance_bin_m=2.0)
    assert pooled.loc[pooled["scope"] == "overall", "n_in_range"].tolist() == [5]
    assert pooled.loc[pooled["scope"] == "distance", "distance_lo_m"].tolist() == [0.0, 2.0, 8.0]
    # the reference rule: the unreachable pedestrian of 'a' counts as fully occluded
    ref = summarize_occlusion(t, out_of_range_as_occluded=True)
    ra = ref[ref["scope"] == "overall"].set_index("dataset").loc["a"]
    assert ra["n_in_range"] == 4 and ra["n_out_of_range"] == 0
    assert ra[list(CATEGORIES)].tolist() == [0.0, 0.0, 0.25, 0.75]


def test_summary_and_table_bad_input():
    s = lidar_scan(origin=(0, 0), heading=0.0, centers=[(1.0, 0.0)])
    with pytest.raises(InputError, match="body_xy"):
        occlusion_table(scan=s, body_xy=[(1.0, 0.0), (2.0, 0.0)])
    with pytest.raises(InputError, match="min_hits"):
        occlusion_table(scan=s, body_xy=[(1.0, 0.0)], min_hits=0)
    with pytest.raises(InputError, match="lacks columns"):
        summarize_occlusion(pd.DataFrame({"distance_m": [1.0]}))
