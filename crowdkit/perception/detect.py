"""A geometric leg detector on one 2D range scan (a classical stand-in for DR-SPAAM, D4.3 2.2.6.1).

D4.3 detects people with DR-SPAAM, a learned detector whose weights cannot be fetched here. This
module is the classical leg detector it replaced (jump-distance segmentation, leg-sized
segments, leg pairing), written for a scan at 40 cm height where a person is two small arcs:

1. **Points.** Ray ``k`` with ``range_min <= r_k < range_max`` is a return, at
   ``p_k = o + r_k (cos theta_k, sin theta_k)``; a miss or a dropped return is no point. The
   detector reads ranges and angles only, never the scan's hit codes (ground truth).
2. **Segments.** Consecutive returns (and, for a 360 deg scan, the last and the first) are in one
   segment when ``|p_{k+1} - p_k| <= jump_m`` and at most ``max_gap_rays`` rays between them
   returned nothing (a dropped return does not split a leg).
3. **Legs.** A segment whose chord ``|p_last - p_first|`` is at most ``max_leg_width_m`` is a
   leg. Its centre lies on the mean bearing theta_c of its rays, at the distance rho that puts
   the points on a circle of radius ``leg_radius_m``: per point, with delta = theta - theta_c,
   rho_i = r_i cos(delta) + sqrt(max(r_L^2 - r_i^2 sin^2(delta), 0)), and rho = mean_i rho_i
   (exact for noise-free points of a circle of radius r_L whose centre is on theta_c).
   A segment wider than a leg but at most ``max_person_width_m`` (two legs side by side
   without a gap, or a circle body) is a person by itself, fitted the same way.
4. **Persons.** Two legs that are each other's nearest leg and at most ``max_leg_pair_m``
   apart are one person at their midpoint. With ``repair_pairs``, such a pair whose legs each
   have an unpaired leg within ``max_leg_pair_m`` joined the inner legs of two persons side by
   side: it becomes two pairs, each leg with its unpaired neighbour (one augmenting step of a
   maximum matching). With ``single_legs`` an unpaired leg (its partner hidden) is a person at
   the leg's centre.
5. **Confidence** in [0, 1]: per leg, the fraction of the rays a lone leg at that distance
   would return, n / (2 asin(r_L / rho) / step), capped at 1; a pair scores the mean of its
   legs, a single leg ``single_leg_weight`` times its own, a wide segment
   ``wide_segment_weight``. Detections below ``min_confidence`` are dropped.

All steps are numpy array operations over the rays of one scan (no per-ray or per-segment
Python loop); pairing uses one leg-by-leg distance matrix.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from crowdkit.errors import InputError

PAIR, SINGLE, WIDE = 0, 1, 2   # how a detection was formed (Detections.kind)


@dataclass(frozen=True)
class DetectorParams:
    """Thresholds of the leg detector, in m (module docstring)."""

    jump_m: float = 0.1
    max_gap_rays: int = 1
    leg_radius_m: float = 0.06
    max_leg_width_m: float = 0.25
    max_person_width_m: float = 0.6
    max_leg_pair_m: float = 0.45
    repair_pairs: bool = True
    single_legs: bool = True
    single_leg_weight: float = 0.5
    wide_segment_weight: float = 0.75
    min_confidence: float = 0.0

    def __post_init__(self) -> None:
        for name in ("jump_m", "leg_radius_m", "max_leg_width_m", "max_person_width_m",
                     "max_leg_pair_m"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and np.isfinite(v) and v > 0):
                raise InputError(f"{name} must be a distance > 0 in m, got {v!r}", argument=name)
        gap = self.max_gap_rays
        if isinstance(gap, bool) or not isinstance(gap, (int, np.integer)) or gap < 0:
            raise InputError(f"max_gap_rays must be an integer >= 0, got {self.max_gap_rays!r}",
                             argument="max_gap_rays")
        if self.max_person_width_m < self.max_leg_width_m:
            raise InputError("max_person_width_m must be >= max_leg_width_m, got "
                             f"{self.max_person_width_m!r} < {self.max_leg_width_m!r}",
                             argument="max_person_width_m")
        for name in ("single_leg_weight", "wide_segment_weight", "min_confidence"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and 0.0 <= v <= 1.0):
                raise InputError(f"{name} must be in [0, 1], got {v!r}", argument=name)


@dataclass(frozen=True, eq=False)
class Detections:
    """Persons found in one scan: centres (n, 2) in m (world frame), confidence (n,), kind (n,)."""

    xy: np.ndarray
    confidence: np.ndarray
    kind: np.ndarray

    def __len__(self) -> int:
        return int(self.xy.shape[0])


def _empty() -> Detections:
    return Detections(xy=np.zeros((0, 2)), confidence=np.zeros(0), kind=np.zeros(0, np.int8))


def segment_scan(ranges: np.ndarray, angles: np.ndarray, *, origin, range_min: float,
                 range_max: float, jump_m: float, max_gap_rays: int, wrap: bool):
    """Returns (points (m, 2), angles (m,), ranges (m,), segment id per point (m,)) of the
    returns in ray order, starting at a segment boundary; segment ids are 0..S-1 in that order."""
    r = np.asarray(ranges, dtype=float)
    a = np.asarray(angles, dtype=float)
    n = r.size
    idx = np.flatnonzero((r >= range_min) & (r < range_max))
    if idx.size == 0:
        return np.zeros((0, 2)), np.zeros(0), np.zeros(0), np.zeros(0, np.int64)
    pts = np.asarray(origin, dtype=float) + r[idx, None] * np.column_stack(
        (np.cos(a[idx]), np.sin(a[idx])))
    # return q is joined to the next return q+1 (cyclically) across at most max_gap_rays misses
    gap_rays = (np.roll(idx, -1) - idx) % n - 1
    link = (gap_rays <= max_gap_rays) & (np.hypot(*(np.roll(pts, -1, axis=0) - pts).T) <= jump_m)
    if not wrap:
        link[-1] = False
    if idx.size == 1 or link.all():
        link[-1] = False                                   # a closed loop: cut it anywhere
    # start the walk after a break so that no segment wraps around the array's end
    order = np.roll(np.arange(idx.size), -(int(np.flatnonzero(~link)[0]) + 1))
    seg = np.cumsum(~np.roll(link, 1)[order]) - 1          # a return starts a segment unless joined
    return pts[order], a[idx[order]], r[idx[order]], seg.astype(np.int64)


def _fit_centres(origin, ang, rng, seg, n_seg, radius_m, step):
    """Centre of each segment on its mean bearing at the distance that fits radius_m."""
    counts = np.bincount(seg, minlength=n_seg)
    # mean bearing from unit vectors (no wrap problem), then per-point offsets delta
    c, s = np.cos(ang), np.sin(ang)
    theta = np.arctan2(np.bincount(seg, s, n_seg), np.bincount(seg, c, n_seg))
    delta = ang - theta[seg]
    rho_i = rng * np.cos(delta) + np.sqrt(np.maximum(
        radius_m ** 2 - (rng * np.sin(delta)) ** 2, 0.0))
    rho = np.bincount(seg, rho_i, n_seg) / counts
    xy = np.asarray(origin, float) + rho[:, None] * np.column_stack((np.cos(theta), np.sin(theta)))
    expected = 2.0 * np.arcsin(np.minimum(radius_m / np.maximum(rho, radius_m), 1.0)) / step
    return xy, np.minimum(counts / np.maximum(expected, 1.0), 1.0)


def detect_persons(scan, params: DetectorParams = DetectorParams()) -> Detections:
    """Persons in a :class:`~crowdkit.sensing.lidar.Scan` (module docstring), world-frame
    centres."""
    ang = np.asarray(scan.angles, dtype=float)
    if ang.size < 2:
        raise InputError("a scan needs at least two rays", argument="scan")
    step = float(ang[1] - ang[0])
    wrap = abs(step * ang.size - 2.0 * np.pi) < 1e-9
    pts, a, r, seg = segment_scan(scan.ranges, ang, origin=scan.origin, range_min=scan.range_min,
                                  range_max=scan.range_max, jump_m=params.jump_m,
                                  max_gap_rays=params.max_gap_rays, wrap=wrap)
    if seg.size == 0:
        return _empty()
    n_seg = int(seg[-1]) + 1
    bounds = np.flatnonzero(np.diff(seg, prepend=-1, append=n_seg))
    first, last = bounds[:-1], bounds[1:] - 1
    width = np.hypot(*(pts[last] - pts[first]).T)
    centre, conf = _fit_centres(scan.origin, a, r, seg, n_seg, params.leg_radius_m, step)
    is_leg = width <= params.max_leg_width_m
    is_wide = ~is_leg & (width <= params.max_person_width_m)

    legs, leg_conf = centre[is_leg], conf[is_leg]
    n = legs.shape[0]
    paired = np.zeros(n, dtype=bool)
    xy_parts, conf_parts, kind_parts = [], [], []
    if n >= 2:
        d = np.hypot(legs[:, None, 0] - legs[None, :, 0], legs[:, None, 1] - legs[None, :, 1])
        np.fill_diagonal(d, np.inf)
        nn = d.argmin(axis=1)
        i = np.flatnonzero((nn[nn] == np.arange(n)) & (np.arange(n) < nn)
                           & (d[np.arange(n), nn] <= params.max_leg_pair_m))
        j = nn[i]
        paired[i] = paired[j] = True
        if params.repair_pairs and i.size:
            i, j = _repair_pairs(d, i, j, paired, params.max_leg_pair_m)
        xy_parts.append(0.5 * (legs[i] + legs[j]))
        conf_parts.append(0.5 * (leg_conf[i] + leg_conf[j]))
        kind_parts.append(np.full(i.size, PAIR, np.int8))
    if params.single_legs:
        xy_parts.append(legs[~paired])
        conf_parts.append(params.single_leg_weight * leg_conf[~paired])
        kind_parts.append(np.full(int((~paired).sum()), SINGLE, np.int8))
    xy_parts.append(centre[is_wide])
    conf_parts.append(np.full(int(is_wide.sum()), params.wide_segment_weight))
    kind_parts.append(np.full(int(is_wide.sum()), WIDE, np.int8))
    xy, cf, kd = np.vstack(xy_parts), np.concatenate(conf_parts), np.concatenate(kind_parts)
    keep = cf >= params.min_confidence
    return Detections(xy=xy[keep], confidence=cf[keep], kind=kd[keep])


def _repair_pairs(d, i, j, paired, max_pair_m):
    """Legs i[k], j[k] paired as mutual nearest, each with an unpaired leg within max_pair_m
    (distinct, claimed by no other pair): the pair joined two persons' inner legs, so pair
    each with its unpaired neighbour instead. Updates ``paired``; returns the new (i, j)."""
    free = np.where(paired[None, :], np.inf, d)
    ki, kj = free[i].argmin(axis=1), free[j].argmin(axis=1)
    ok = ((free[i, ki] <= max_pair_m) & (free[j, kj] <= max_pair_m) & (ki != kj))
    claimed = np.concatenate([ki[ok], kj[ok]])
    once = np.bincount(claimed, minlength=d.shape[0]) == 1
    ok &= once[ki] & once[kj]
    if not ok.any():
        return i, j
    paired[ki[ok]] = paired[kj[ok]] = True
    return np.concatenate([i[~ok], i[ok], j[ok]]), np.concatenate([j[~ok], ki[ok], kj[ok]])
