"""A geometric leg detector on one 2D range scan (a classical stand-in for DR-SPAAM, D4.3 2.2.6.1).

D4.3 detects people with DR-SPAAM, whose weights cannot be fetched here; this is the classical
leg detector it replaced, for a scan at 40 cm height where a person is two small arcs. It reads
ranges and angles only, never the scan's hit codes (ground truth):

1. points: ray k with range_min <= r_k < range_max is a return at o + r_k (cos th_k, sin th_k);
2. segments: consecutive returns (wrapping for a 360 deg scan) closer than ``jump_m``, with at
   most ``max_gap_rays`` silent rays between them;
3. legs: a segment with chord <= ``max_leg_width_m``, centred on its mean bearing th_c at
   rho = mean_i [r_i cos d_i + sqrt(max(r_L^2 - r_i^2 sin^2 d_i, 0))], d_i = th_i - th_c
   (r_L = ``leg_radius_m``); a segment up to ``max_person_width_m`` is a person by itself;
4. persons: mutually nearest legs at most ``max_leg_pair_m`` apart, at their midpoint;
   ``repair_pairs`` splits a pair that joined two side-by-side persons' inner legs; with
   ``single_legs`` an unpaired leg is a person;
5. confidence in [0, 1]: the fraction of the rays a lone leg at rho would return, a pair the
   mean of its legs, times ``single_leg_weight`` / ``wide_segment_weight``; below
   ``min_confidence`` dropped.

numpy array operations over the rays of one scan; measurements: docs/perception.md.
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
