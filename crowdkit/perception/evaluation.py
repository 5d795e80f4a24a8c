"""Detector and tracker evaluation against ground truth.

Detector: per frame, detections and persons matched one-to-one (Hungarian on centre distance,
within ``match_m`` = 0.5 m); precision = TP / detections, recall = TP / persons in range,
``recall_visible`` = TP / persons hit by a noise-free ray, centre error = mean matched distance
(m); binned by distance to the robot.

Tracker: CLEAR-MOT (Bernardin & Stiefelhagen 2008) and IDF1 (Ristani et al. 2016) counted by
``motmetrics``, one accumulator per robot's sequence (distances NaN beyond ``match_m``, its
``max_d`` convention), fragmentations by :func:`fragmentations` on its event table; sequences
pooled by summing counts: MOTA = 1 - (FN + FP + IDSW) / GT, MOTP = matched distance / matches
(m), IDF1 = 2 IDTP / (2 IDTP + IDFP + IDFN). Ground truth, ``COUNTINGS``, each logged by name:

- ``visible``: persons hit by a noise-free ray (a track on an occluded person is a FP);
- ``dontcare``: those, with occluded persons in range as don't-care (MOTChallenge's ignore
  regions): tracks matched one-to-one to all persons (visible first), a track on an occluded
  person removed before counting (:func:`dontcare_mask`);
- ``in_range``: every person within the LiDAR's range.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy.optimize import linear_sum_assignment

from crowdkit.errors import InputError

COUNTS = ("num_frames", "num_objects", "num_predictions", "num_matches", "num_misses",
          "num_false_positives", "num_switches", "num_fragmentations", "idtp", "idfp", "idfn",
          "mostly_tracked", "mostly_lost", "num_unique_objects")


def distances(a, b) -> np.ndarray:
    """(len(a), len(b)) Euclidean distances between point sets (n, 2), (m, 2)."""
    a = np.asarray(a, float).reshape(-1, 2)
    b = np.asarray(b, float).reshape(-1, 2)
    return np.hypot(a[:, None, 0] - b[None, :, 0], a[:, None, 1] - b[None, :, 1])


def match_points(a, b, *, match_m: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One-to-one matching of a (n, 2) and b (m, 2) within ``match_m``: (i, j, distance)."""
    d = distances(a, b)
    if d.size == 0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0)
    i, j = linear_sum_assignment(np.where(d <= match_m, d, 1e9))
    ok = d[i, j] <= match_m
    return i[ok], j[ok], d[i[ok], j[ok]]


COUNTINGS = ("visible", "dontcare", "in_range")


def dontcare_mask(gt_xy, dontcare, hyp_xy, *, match_m: float) -> np.ndarray:
    """Bool per hypothesis (n,): True where it is kept, False where it is matched to a
    don't-care person. ``gt_xy`` (k, 2) all persons, ``dontcare`` (k,) bool.

    The matching prefers a counted person: the cost of a don't-care pair is raised by
    ``match_m`` so that a track within reach of a visible person is matched to it.
    """
    hyp = np.asarray(hyp_xy, float).reshape(-1, 2)
    keep = np.ones(len(hyp), bool)
    dc = np.asarray(dontcare, bool)
    if not dc.any() or not len(hyp):
        return keep
    d = distances(hyp, gt_xy)
    cost = np.where(d <= match_m, d + match_m * dc[None, :], 1e9)
    i, j = linear_sum_assignment(cost)
    ok = cost[i, j] < 1e9
    keep[i[ok & dc[j]]] = False
    return keep


def summarize_detections(gt: pd.DataFrame, det: pd.DataFrame, *, distance_bin_m: float,
                         range_max_m: float) -> pd.DataFrame:
    """Per distance bin and overall: precision, recall, recall_visible, centre_error_m.

    ``gt``: one row per person in range with columns distance_m, visible (bool), matched
    (bool), error_m (NaN when unmatched); ``det``: one row per detection with distance_m and
    matched (bool).
    """
    if not (np.isfinite(distance_bin_m) and distance_bin_m > 0):
        raise InputError(f"distance_bin_m must be > 0, got {distance_bin_m!r}",
                         argument="distance_bin_m")
    edges = np.arange(0.0, range_max_m + distance_bin_m, distance_bin_m)
    rows = []

    def _row(name, lo, g, d):
        tp = int(g["matched"].sum())
        vis = int(g["visible"].sum())
        rows.append({"bin": name, "lo_m": lo[0], "hi_m": lo[1], "n_persons": len(g),
                     "n_visible": vis, "n_detections": len(d), "tp": tp,
                     "precision": d["matched"].mean() if len(d) else np.nan,
                     "recall": tp / len(g) if len(g) else np.nan,
                     "recall_visible": g.loc[g["visible"], "matched"].mean() if vis else np.nan,
                     "centre_error_m": g["error_m"].mean() if tp else np.nan})

    gb = np.digitize(gt["distance_m"].to_numpy(), edges) - 1
    db = np.digitize(det["distance_m"].to_numpy(), edges) - 1
    for k in range(edges.size - 1):
        _row(f"{edges[k]:g}-{edges[k + 1]:g}", (edges[k], edges[k + 1]), gt[gb == k], det[db == k])
    _row("overall", (0.0, range_max_m), gt, det)
    return pd.DataFrame(rows)


def mot_accumulator(gt_ids, gt_xy, hyp_ids, hyp_xy, *, match_m: float):
    """A motmetrics accumulator of one sequence: lists per frame of ids (k,) and positions
    (k, 2)."""
    import motmetrics as mm

    acc = mm.MOTAccumulator(auto_id=False)
    for f, (go, gx, ho, hx) in enumerate(zip(gt_ids, gt_xy, hyp_ids, hyp_xy)):
        d = distances(gx, hx)
        acc.update(list(np.asarray(go).tolist()), list(np.asarray(ho).tolist()),
                   np.where(d <= match_m, d, np.nan), frameid=f)
    return acc


def fragmentations(events: pd.DataFrame) -> int:
    """motmetrics' ``num_fragmentations`` on an accumulator's ``mot_events``, vectorised.

    Per ground-truth object, within the span from its first to its last non-MISS event, the
    number of changes from a non-MISS event to a MISS event (motmetrics loops over objects).
    """
    ev = events[events["Type"].isin(["MATCH", "SWITCH", "MISS"])]
    oid = ev["OId"].to_numpy()
    order = np.argsort(oid, kind="stable")                   # event order kept within an object
    oid = oid[order]
    miss = (ev["Type"].to_numpy() == "MISS")[order]
    if oid.size == 0:
        return 0
    new = np.r_[True, oid[1:] != oid[:-1]]
    grp = np.cumsum(new) - 1
    pos = np.arange(oid.size)
    hit = np.where(~miss, pos, -1)
    last = np.maximum.reduceat(hit, np.flatnonzero(new))[grp]
    first_hit = np.where(~miss, pos, oid.size)
    first = np.minimum.reduceat(first_hit, np.flatnonzero(new))[grp]
    inside = (pos > first) & (pos <= last)
    prev_miss = np.r_[False, miss[:-1]]
    return int((inside & miss & ~prev_miss).sum())


def mot_counts(acc) -> dict[str, float]:
    """motmetrics' counts of one accumulator (``COUNTS``) and the sum of matched distances."""
    import motmetrics as mm

    mh = mm.metrics.create()
    names = [c for c in COUNTS if c != "num_fragmentations"]
    s = mh.compute(acc, metrics=names + ["motp"], name="seq").iloc[0]
    out = {k: float(s[k]) for k in names}
    out["num_fragmentations"] = float(fragmentations(acc.mot_events))
    out["sum_distance_m"] = float(s["motp"]) * out["num_matches"] if out["num_matches"] else 0.0
    return out


def clear_mot(counts: list[dict[str, float]] | dict[str, float]) -> dict[str, float]:
    """MOTA, MOTP (m), IDF1, IDSW, fragmentations of pooled counts (module docstring)."""
    parts = [counts] if isinstance(counts, dict) else list(counts)
    tot = {k: float(sum(c[k] for c in parts)) for k in (*COUNTS, "sum_distance_m")}
    gt = tot["num_objects"]
    id_den = 2 * tot["idtp"] + tot["idfp"] + tot["idfn"]
    return {
        "mota": 1.0 - (tot["num_misses"] + tot["num_false_positives"] + tot["num_switches"]) / gt
        if gt else float("nan"),
        "motp_m": (tot["sum_distance_m"] / tot["num_matches"] if tot["num_matches"]
                   else float("nan")),
        "idf1": 2 * tot["idtp"] / id_den if id_den else float("nan"),
        "id_switches": tot["num_switches"],
        "fragmentations": tot["num_fragmentations"],
        "recall": tot["num_matches"] / gt if gt else float("nan"),
        "precision": tot["num_matches"] / tot["num_predictions"] if tot["num_predictions"]
        else float("nan"),
        "gt_objects": gt, "misses": tot["num_misses"],
        "false_positives": tot["num_false_positives"],
        "mostly_tracked": tot["mostly_tracked"], "mostly_lost": tot["mostly_lost"],
        "unique_objects": tot["num_unique_objects"],
    }
