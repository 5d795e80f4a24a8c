"""Occlusion of each pedestrian seen by the robot's LiDAR, and D4.3's severity categories.

Per pedestrian i of one scan (D4.3 §2.2.6.4.1, reference ``occlusion_severity``):

    occ_i = 1 - h_i / a_i

with ``h_i`` the rays whose nearest hit is i and ``a_i`` the rays that would hit i if it stood
alone within range (``Scan.alone_hits``, same hit rules), so ``0 <= h_i <= a_i``. A pedestrian
with ``a_i = 0`` is ``in_range=False`` with ``occlusion = NaN`` (the reference's 100 % is the
option ``summarize_occlusion(..., out_of_range_as_occluded=True)``); ``detected = h_i >=
min_hits`` (default 1 ray); ``distance_m`` is centre to sensor.

Severity categories (D4.3): fully visible [0, 15 %), partially occluded [15, 50 %), largely
occluded [50, 85 %), fully occluded [85, 100 %] (the reference's edges [0, 15, 50, 85, 101]),
computed from the integer counts, so 15 % is exactly 15 %. Choices: docs/perception.md.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd

from crowdkit.errors import InputError
from crowdkit.sensing.lidar import Scan

CATEGORIES: tuple[str, ...] = (
    "fully_visible", "partially_occluded", "largely_occluded", "fully_occluded")
CATEGORY_EDGES_PCT: tuple[float, ...] = (0.0, 15.0, 50.0, 85.0, 100.0)

OCCLUSION_COLUMNS: tuple[str, ...] = (
    "distance_m", "in_range", "hits", "alone_hits", "occlusion", "detected")


def occlusion_from_counts(*, hits, alone_hits, min_hits: int = 1) -> dict[str, np.ndarray]:
    """Arrays in_range, occlusion (fraction, NaN when a_i = 0) and detected from h_i and a_i."""
    if isinstance(min_hits, bool) or not isinstance(min_hits, (int, np.integer)) or min_hits < 1:
        raise InputError(f"min_hits must be an integer >= 1, got {min_hits!r}")
    h = np.asarray(hits, dtype=np.int64)
    a = np.asarray(alone_hits, dtype=np.int64)
    if h.shape != a.shape:
        raise InputError(f"hits {h.shape} and alone_hits {a.shape} differ in shape")
    in_range = a > 0
    with np.errstate(divide="ignore", invalid="ignore"):
        occ = np.where(in_range, (a - h) / np.where(in_range, a, 1), np.nan)
    return {"in_range": in_range, "occlusion": occ, "detected": h >= min_hits}


def occlusion_table(*, scan: Scan, body_xy, body_ids=None, min_hits: int = 1) -> pd.DataFrame:
    """One row per body of ``scan``: body_id, distance_m, in_range, hits, alone_hits,
    occlusion, detected.

    ``body_xy`` (n_bodies, 2) are the pedestrians' positions in metres; ``body_ids`` label
    the rows (default 0..n-1).
    """
    xy = np.asarray(body_xy, dtype=float).reshape(-1, 2)
    if xy.shape[0] != scan.n_bodies:
        raise InputError(f"body_xy has {xy.shape[0]} rows, the scan has {scan.n_bodies} bodies")
    ids = np.arange(scan.n_bodies) if body_ids is None else np.asarray(body_ids)
    if ids.shape != (scan.n_bodies,):
        raise InputError(f"body_ids must have one id per body ({scan.n_bodies})")
    h = scan.hits
    out = occlusion_from_counts(hits=h, alone_hits=scan.alone_hits, min_hits=min_hits)
    return pd.DataFrame({
        "body_id": ids,
        "distance_m": np.hypot(xy[:, 0] - scan.origin[0], xy[:, 1] - scan.origin[1]),
        "in_range": out["in_range"],
        "hits": h,
        "alone_hits": scan.alone_hits.astype(np.int64),
        "occlusion": out["occlusion"],
        "detected": out["detected"],
    })


def occlusion_pct(table: pd.DataFrame) -> pd.Series:
    """Occlusion in percent; exact from hits/alone_hits when present, else from ``occlusion``."""
    if {"hits", "alone_hits"} <= set(table.columns):
        a = table["alone_hits"].to_numpy(dtype=float)
        h = table["hits"].to_numpy(dtype=float)
        with np.errstate(divide="ignore", invalid="ignore"):
            pct = np.where(a > 0, 100.0 * (a - h) / a, np.nan)
        return pd.Series(pct, index=table.index, name="occlusion_pct")
    if "occlusion" not in table.columns:
        raise InputError("occlusion table needs 'occlusion' or 'hits' and 'alone_hits' columns")
    return (100.0 * table["occlusion"].astype(float)).round(9).rename("occlusion_pct")


def occlusion_category(table: pd.DataFrame) -> pd.Series:
    """D4.3 category of each row (ordered categorical; NaN where not in range)."""
    pct = occlusion_pct(table)
    # [0,15) [15,50) [50,85) [85,100]: right-open bins, with 100 % kept in the last one.
    edges = list(CATEGORY_EDGES_PCT[:-1]) + [np.inf]
    cat = pd.cut(pct, bins=edges, right=False, labels=list(CATEGORIES))
    return cat.rename("category")


def summarize_occlusion(table: pd.DataFrame, *, by: Sequence[str] = ("dataset",),
                        distance_bin_m: float = 1.0,
                        out_of_range_as_occluded: bool = False) -> pd.DataFrame:
    """Fractions of in-range pedestrians per D4.3 category, overall and per distance bin.

    ``table`` has the columns of :func:`occlusion_table` (plus the ``by`` keys, e.g. the
    output of ``sense_crowd``). One row per group and scope: ``scope="overall"`` (distance
    columns NaN) and ``scope="distance"`` per bin [distance_lo_m, distance_hi_m). Columns:
    ``by``..., scope, distance_lo_m, distance_hi_m, n_in_range, n_out_of_range, the four
    category fractions (of the in-range rows; NaN when there are none) and detected_fraction
    (of the in-range rows). ``out_of_range_as_occluded=True`` is the reference code's rule:
    unreachable pedestrians count as in range and fully occluded (their distance bin is kept;
    the reference also moves them to bin 8).
    """
    by = list(by)
    missing = [c for c in by + ["distance_m", "in_range", "detected"] if c not in table.columns]
    if missing:
        raise InputError(f"occlusion table lacks columns {missing}")
    if not (np.isfinite(distance_bin_m) and distance_bin_m > 0):
        raise InputError(f"distance_bin_m must be > 0, got {distance_bin_m!r}")
    in_range = table["in_range"].to_numpy(dtype=bool)
    cat = occlusion_category(table).to_numpy()
    if out_of_range_as_occluded:
        cat = np.where(in_range, cat, "fully_occluded")
        in_range = np.ones_like(in_range)
    t = pd.DataFrame({c: table[c].to_numpy() for c in by})
    t["_all"] = 0  # a constant key, so that an empty ``by`` still groups
    t["bin"] = np.floor(table["distance_m"].to_numpy(dtype=float) / distance_bin_m)
    t["n_in_range"] = in_range.astype(np.int64)
    t["n_out_of_range"] = (~in_range).astype(np.int64)
    t["_detected"] = (table["detected"].to_numpy(dtype=bool) & in_range).astype(np.int64)
    for c in CATEGORIES:
        t[c] = (cat == c).astype(np.int64)
    sums = ["n_in_range", "n_out_of_range", "_detected", *CATEGORIES]

    def _fractions(keys: list[str]) -> pd.DataFrame:
        res = t.groupby(keys, sort=True, dropna=False)[sums].sum().reset_index()
        n = res["n_in_range"].where(res["n_in_range"] > 0)
        for c in CATEGORIES:
            res[c] = res[c] / n
        res["detected_fraction"] = res.pop("_detected") / n
        return res

    overall = _fractions(by + ["_all"])
    overall["scope"] = "overall"
    overall["distance_lo_m"] = np.nan
    overall["distance_hi_m"] = np.nan
    per_bin = _fractions(by + ["_all", "bin"])
    per_bin["scope"] = "distance"
    per_bin["distance_lo_m"] = per_bin.pop("bin") * float(distance_bin_m)
    per_bin["distance_hi_m"] = per_bin["distance_lo_m"] + float(distance_bin_m)
    cols = [*by, "scope", "distance_lo_m", "distance_hi_m", "n_in_range", "n_out_of_range",
            *CATEGORIES, "detected_fraction"]
    out = pd.concat([overall[cols], per_bin[cols]], ignore_index=True)
    out["scope"] = out["scope"].astype("string")
    return out
